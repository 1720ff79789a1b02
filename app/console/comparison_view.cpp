#include "comparison_view.hpp"

#include <QtConcurrent/QtConcurrentRun>

#include <qwt_legend.h>
#include <qwt_plot.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_marker.h>
#include <qwt_text.h>

#include <QComboBox>
#include <QFile>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QSplitter>
#include <QTableWidget>
#include <QTextStream>
#include <QVBoxLayout>
#include <cmath>

#include "archi/trajectory/path.hpp"
#include "move_planner.hpp"
#include "palette.hpp"
#include "qt_text.hpp"
#include "strategy_panel.hpp"
#include "telemetry_recorder.hpp"

namespace archi::console {
namespace {

QwtPlot* make_plot(const QString& title, const QString& y_title) {
  auto* plot = new QwtPlot();
  QwtText t(title);
  QFont f = t.font();
  f.setPointSize(10);
  t.setFont(f);
  plot->setTitle(t);
  plot->setCanvasBackground(Qt::white);
  QwtText x("time from the start of the motion (ms)"), y(y_title);
  f.setPointSize(9);
  x.setFont(f);
  y.setFont(f);
  plot->setAxisTitle(QwtAxis::XBottom, x);
  plot->setAxisTitle(QwtAxis::YLeft, y);
  auto* grid = new QwtPlotGrid();
  grid->setMajorPen(QColor(0, 0, 0, 40), 0.0, Qt::DotLine);
  grid->attach(plot);
  auto* legend = new QwtLegend();
  plot->insertLegend(legend, QwtPlot::TopLegend);
  return plot;
}

const char* kColumns[] = {"strategy",        "peak |F| (N)",       "vs Euclidean",
                          "paper peak (N)",  "paper vs Euclidean", "peak |e_x| (mm)",
                          "peak |e_y| (mm)", "peak |e_θ| (°)",     "fastest cycle (s)"};
constexpr int kCycleColumn = 8;

QString percent(double ratio) {
  if (std::abs(ratio - 1.0) < 5e-4) return "reference";
  return QString("%1%2 %")
      .arg(ratio >= 1.0 ? "+" : "−")
      .arg(std::abs(ratio - 1.0) * 100.0, 0, 'f', 1);
}

}  // namespace

ComparisonView::ComparisonView(ComparisonRunner& runner, ProgramSource program,
                               const MachineConfig& config, QWidget* parent)
    : QWidget(parent), runner_(runner), program_(std::move(program)) {
  auto* layout = new QVBoxLayout(this);
  auto* controls = new QHBoxLayout();
  controls->addWidget(new QLabel("Motion"));
  motion_ = new QComboBox();
  motion_->addItem("The paper's move: (950, −500 mm, 90°) → (1350, −650 mm, 0°) in 400 ms");
  motion_->addItem("The loaded program");
  controls->addWidget(motion_);
  controls->addWidget(new QLabel("Curves"));
  curves_ = new QComboBox();
  curves_->addItem("peak |F| over the drives");
  curves_->addItem("all four drives");
  controls->addWidget(curves_);
  run_ = new QPushButton("Run comparison");
  run_->setMinimumHeight(32);
  png_ = new QPushButton("Export PNG…");
  csv_ = new QPushButton("Export CSV…");
  controls->addWidget(run_);
  controls->addWidget(png_);
  controls->addWidget(csv_);
  controls->addStretch(1);
  layout->addLayout(controls);
  progress_ = new QLabel(
      "Runs the motion once per strategy on the core (select, move to the "
      "start, run, record) and overlays the results.");
  progress_->setWordWrap(true);
  layout->addWidget(progress_);

  page_ = new QWidget();
  auto* page = new QVBoxLayout(page_);
  page->setContentsMargins(0, 0, 0, 0);
  forces_ = make_plot("Drive forces under each strategy", "force (N)");
  internal_ = make_plot("Internal force λ under each strategy", "λ (N)");
  auto* split = new QSplitter(Qt::Vertical);
  split->addWidget(forces_);
  split->addWidget(internal_);
  split->setStretchFactor(0, 3);
  split->setStretchFactor(1, 2);
  page->addWidget(split, 1);
  table_ = new QTableWidget(kStrategies, static_cast<int>(std::size(kColumns)));
  QStringList headers;
  for (const char* c : kColumns) headers << c;
  table_->setHorizontalHeaderLabels(headers);
  table_->verticalHeader()->setVisible(false);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionMode(QAbstractItemView::NoSelection);
  table_->setFixedHeight(table_->horizontalHeader()->height() + 3 * 30 + 6);
  for (int r = 0; r < kStrategies; ++r) table_->setRowHeight(r, 30);
  page->addWidget(table_);
  auto* caption = new QLabel(
      "Paper (Marquet et al. 2002, IV): peak drive force 152 / 141 / 120 N "
      "(+8 %, reference, −15 %); tracking errors below 2.5 mm on x and y "
      "and 0.5° on θ. Absolute forces depend on masses and friction the "
      "paper does not give: compare the ratios.");
  caption->setWordWrap(true);
  caption->setStyleSheet("color: #444");
  page->addWidget(caption);
  auto* cycle = new QLabel(QString("Fastest cycle: the paper's move as fast as these drives allow "
                                   "(%1 N, %2 m/s each), planned under each strategy.")
                               .arg(config.machine.limits.drive_force, 0, 'f', 0)
                               .arg(config.machine.limits.drive_speed, 0, 'f', 2));
  cycle->setWordWrap(true);
  cycle->setStyleSheet("color: #444");
  page->addWidget(cycle);
  layout->addWidget(page_, 1);
  show_results();

  connect(run_, &QPushButton::clicked, this, &ComparisonView::runRequested);
  connect(&check_, &QFutureWatcher<ProgramCheck>::finished, this,
          &ComparisonView::on_program_checked);
  connect(curves_, &QComboBox::currentIndexChanged, this, &ComparisonView::draw_curves);
  connect(png_, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, "Export the comparison as PNG",
                                                   "archi-comparison.png", "PNG (*.png)");
    if (!f.isEmpty() && !write_png(f)) progress_->setText("Could not write " + f);
  });
  connect(csv_, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, "Export the comparison data as CSV",
                                                   "archi-comparison.csv", "CSV (*.csv)");
    QString error;
    if (!f.isEmpty() && !write_csv(f, &error)) progress_->setText(error);
  });
  connect(&cycles_, &QFutureWatcher<std::array<double, kStrategies>>::finished, this, [this] {
    cycle_times_ = cycles_.result();
    show_results();
    emit cycleTimesPlanned();
  });
  cycles_.setFuture(QtConcurrent::run([config] { return fastest_cycle_times(config); }));
  connect(&runner_, &ComparisonRunner::progress, progress_, &QLabel::setText);
  connect(&runner_, &ComparisonRunner::finished, this, [this](bool ok, const QString& message) {
    progress_->setText(ok ? "Done: the core ran the motion under each strategy. The machine "
                            "is back on the strategy it had before."
                          : "Comparison stopped: " + message);
    run_->setEnabled(true);
    show_results();
    emit finished(ok);
  });
}

bool ComparisonView::run(bool simulated, double preload_N) {
  if (check_.isRunning()) {
    progress_->setText("The program is still being checked: the comparison starts when it passes.");
    return false;
  }
  if (motion_->currentIndex() == 0) {
    std::vector<Segment> motion;
    motion.push_back(paper_move_segment());
    return begin(std::move(motion), simulated, preload_N);
  }
  QString why;
  const auto job = program_.job(&why);
  if (!job) {
    progress_->setText("Cannot compare the program: " + why);
    return false;
  }
  pending_ = {program_.generation(), simulated, preload_N};
  progress_->setText("Checking the program from the paper's start pose…");
  run_->setEnabled(false);
  check_.setFuture(QtConcurrent::run(job));
  return true;
}

void ComparisonView::on_program_checked() {
  const ProgramCheck c = check_.result();
  run_->setEnabled(true);
  if (motion_->currentIndex() != 1 || program_.generation() != pending_.generation) {
    progress_->setText(
        "Another program was loaded while it was checked: run the comparison again.");
    return;
  }
  if (!c.ok) {
    progress_->setText("Cannot compare the program: " + qt_text(to_string(c.error)));
    return;
  }
  begin(c.segments, pending_.simulated, pending_.preload_N);
}

bool ComparisonView::begin(std::vector<Segment> motion, bool simulated, double preload_N) {
  if (!simulated && QMessageBox::question(
                        this, "Run on the real machine?",
                        "The core drives real hardware, not the simulated plant. The "
                        "comparison moves the machine three times. Run it?") != QMessageBox::Yes)
    return false;
  QString error;
  if (!runner_.start(std::move(motion), preload_N, &error)) {
    progress_->setText("Cannot start the comparison: " + error);
    return false;
  }
  run_->setEnabled(false);
  return true;
}

void ComparisonView::set_commands_enabled(bool on) {
  run_->setEnabled(on && !runner_.running());
  if (!on && runner_.running()) runner_.cancel("commands are not available");
}

void ComparisonView::show_results() {
  const auto& runs = runner_.runs();
  const StrategyRun* euclid = nullptr;
  for (const StrategyRun& r : runs)
    if (r.strategy == Strategy::min_euclidean) euclid = &r;
  for (int row = 0; row < kStrategies; ++row) {
    const auto s = static_cast<Strategy>(row);
    const StrategyRun* run = nullptr;
    for (const StrategyRun& r : runs)
      if (r.strategy == s && !r.samples.empty()) run = &r;
    const double paper = kPaperPeakForce_N[static_cast<std::size_t>(row)];
    QStringList cells{strategy_title(s),
                      "—",
                      "—",
                      QString::number(paper, 'f', 0),
                      percent(paper / kPaperPeakForce_N[1]),
                      "—",
                      "—",
                      "—",
                      "planning…"};
    if (cycle_times_) {
      const double t = (*cycle_times_)[static_cast<std::size_t>(row)];
      const double euclid_t = (*cycle_times_)[static_cast<std::size_t>(Strategy::min_euclidean)];
      cells[kCycleColumn] = t <= 0.0 ? QString("refused")
                            : euclid_t > 0.0
                                ? QString("%1 (%2)").arg(t, 0, 'f', 3).arg(percent(t / euclid_t))
                                : QString::number(t, 'f', 3);
    }
    if (run) {
      cells[1] = QString::number(run->peak_force_N, 'f', 1);
      if (euclid && euclid->peak_force_N > 0.0)
        cells[2] = percent(run->peak_force_N / euclid->peak_force_N);
      cells[5] = QString::number(run->peak_error_x_mm, 'f', 3);
      cells[6] = QString::number(run->peak_error_y_mm, 'f', 3);
      cells[7] = QString::number(run->peak_error_theta_deg, 'f', 3);
    }
    for (int c = 0; c < cells.size(); ++c) {
      auto* item = new QTableWidgetItem(cells[c]);
      item->setTextAlignment(c == 0 ? Qt::AlignLeft | Qt::AlignVCenter : Qt::AlignCenter);
      if (c == 0) item->setForeground(strategy_color(row));
      table_->setItem(row, c, item);
    }
  }
  draw_curves();
}

void ComparisonView::draw_curves() {
  for (QwtPlot* p : {forces_, internal_}) p->detachItems(QwtPlotItem::Rtti_PlotCurve, true);
  const bool all = curves_->currentIndex() == 1;
  const Qt::PenStyle styles[4] = {Qt::SolidLine, Qt::DashLine, Qt::DotLine, Qt::DashDotLine};
  for (const StrategyRun& run : runner_.runs()) {
    if (run.samples.empty()) continue;
    const int si = static_cast<int>(run.strategy);
    const QColor color = strategy_color(si);
    QVector<double> t, peak, lambda;
    QVector<double> drive[4];
    for (const TelemetrySample& s : run.samples) {
      t.push_back((s.time - run.motion_start_s) * 1000.0);
      double m = 0.0;
      for (int d = 0; d < 4; ++d) {
        m = std::max(m, std::abs(s.drive_force[d]));
        drive[d].push_back(s.drive_force[d]);
      }
      peak.push_back(m);
      lambda.push_back(s.internal_force);
    }
    const QString name = strategy_title(run.strategy);
    if (all) {
      for (int d = 0; d < 4; ++d) {
        auto* c = new QwtPlotCurve(QString("%1 F%2").arg(name).arg(d + 1));
        c->setPen(color, 1.3, styles[d]);
        c->setSamples(t, drive[d]);
        c->setItemAttribute(QwtPlotItem::Legend, d == 0);
        c->attach(forces_);
      }
    } else {
      auto* c = new QwtPlotCurve(name + QString(" (peak %1 N)").arg(run.peak_force_N, 0, 'f', 0));
      c->setPen(color, 1.8);
      c->setSamples(t, peak);
      c->attach(forces_);
    }
    auto* l = new QwtPlotCurve(name);
    l->setPen(color, 1.6);
    l->setSamples(t, lambda);
    l->attach(internal_);
  }
  forces_->setAxisTitle(QwtAxis::YLeft, all ? "F_i (N)" : "max_i |F_i| (N)");
  forces_->replot();
  internal_->replot();
}

bool ComparisonView::write_png(const QString& path) const {
  return page_->grab().save(path, "PNG");
}

bool ComparisonView::write_csv(const QString& path, QString* error) const {
  QFile file(path);
  if (!file.open(QIODevice::WriteOnly | QIODevice::Truncate | QIODevice::Text)) {
    if (error) *error = QString("cannot write %1: %2").arg(path, file.errorString());
    return false;
  }
  QTextStream out(&file);
  out << "# ARCHI strategy comparison; summary first, then every tick of every run\n";
  for (const char* c : kColumns) out << c << (c == kColumns[std::size(kColumns) - 1] ? "\n" : ",");
  for (int r = 0; r < kStrategies; ++r) {
    for (int c = 0; c < table_->columnCount(); ++c)
      out << table_->item(r, c)->text() << (c + 1 < table_->columnCount() ? "," : "\n");
  }
  out << "\nstrategy,time_from_start_s," << TelemetryRecorder::header() << '\n';
  for (const StrategyRun& run : runner_.runs())
    for (const TelemetrySample& s : run.samples)
      out << qt_text(strategy_name(run.strategy)) << ','
          << QString::number(s.time - run.motion_start_s, 'f', 6) << ','
          << TelemetryRecorder::row(s) << '\n';
  return true;
}

QString ComparisonView::table_text() const {
  QString text;
  for (int r = 0; r < kStrategies; ++r) {
    QStringList cells;
    for (int c = 0; c < table_->columnCount(); ++c) cells << table_->item(r, c)->text();
    text += cells.join(" | ") + '\n';
  }
  return text;
}

}  // namespace archi::console
