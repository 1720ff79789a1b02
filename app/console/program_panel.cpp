#include "program_panel.hpp"

#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSlider>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>

#include "archi/motion/plan_check.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/trajectory/sample.hpp"
#include "move_planner.hpp"
#include "program_view.hpp"
#include "qt_text.hpp"

namespace archi::console {

ProgramCheck plan_and_check(const Program& program, const Pose& start, const Machine& machine,
                            const ControlSettings& control) {
  ProgramCheck c;
  const PlannedProgram planned = plan_program(program, start, ProgramPlanning{});
  if (!planned) {
    c.error = planned.error();
    return c;
  }
  c.segments = planned->segments;
  c.duration_s = planned->duration();
  for (const Segment& s : c.segments) {
    const int n = std::clamp(static_cast<int>(s.duration / 0.01), 1, 200);
    for (int i = 0; i <= n; ++i) c.path.push_back(sample(s, s.duration * i / n).pose);
  }
  c.verdict = check_plan(machine, control, c.segments);
  if (!c.verdict.ok) {
    const int line = c.verdict.segment >= 0
                         ? c.segments[static_cast<std::size_t>(c.verdict.segment)].source_line
                         : 0;
    c.error = ProgramError{line, 0, c.verdict.reason};
    return c;
  }
  c.ok = true;
  return c;
}

ProgramPanel::ProgramPanel(const MachineConfig& config, QWidget* parent)
    : QWidget(parent), config_(config), start_(paper_move_start()) {
  auto* layout = new QVBoxLayout(this);
  auto* top = new QHBoxLayout();
  open_ = new QPushButton("Open…");
  title_ = new QLabel("no program loaded");
  title_->setWordWrap(true);
  top->addWidget(open_);
  top->addWidget(title_, 1);
  layout->addLayout(top);
  view_ = new ProgramView();
  layout->addWidget(view_, 1);
  status_ = new QLabel();
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(status_);

  auto* run = new QGridLayout();
  run_start_ = new QPushButton("Start");
  pause_ = new QPushButton("Pause");
  resume_ = new QPushButton("Resume");
  stop_ = new QPushButton("Stop");
  run->addWidget(run_start_, 0, 0);
  run->addWidget(pause_, 0, 1);
  run->addWidget(resume_, 0, 2);
  run->addWidget(stop_, 0, 3);
  run->addWidget(new QLabel("Feed"), 1, 0);
  feed_ = new QSlider(Qt::Horizontal);
  feed_->setRange(0, 100);
  feed_->setValue(100);
  feed_->setPageStep(10);
  run->addWidget(feed_, 1, 1, 1, 2);
  feed_text_ = new QLabel("100 %");
  run->addWidget(feed_text_, 1, 3);
  layout->addLayout(run);

  connect(open_, &QPushButton::clicked, this, [this] {
    const QString file =
        QFileDialog::getOpenFileName(this, "Open a machining program", QString(),
                                     "G-code (*.ngc *.nc *.gcode *.txt);;All files (*)");
    if (!file.isEmpty()) load_file(file);
  });
  connect(run_start_, &QPushButton::clicked, this, &ProgramPanel::startRequested);
  connect(pause_, &QPushButton::clicked, this, &ProgramPanel::pauseRequested);
  connect(resume_, &QPushButton::clicked, this, &ProgramPanel::resumeRequested);
  connect(stop_, &QPushButton::clicked, this, &ProgramPanel::stopRequested);
  connect(feed_, &QSlider::valueChanged, this, [this](int v) {
    feed_text_->setText(QString("%1 %").arg(v));
    emit feedOverrideChanged(v / 100.0);
  });
  connect(&watcher_, &QFutureWatcher<ProgramCheck>::finished, this, &ProgramPanel::on_checked);
  update_buttons();
}

bool ProgramPanel::load_file(const QString& path) {
  QFile file(path);
  if (!file.open(QIODevice::ReadOnly | QIODevice::Text)) {
    parsed_.reset();
    view_->set_program_text(QString());
    title_->setText(QFileInfo(path).fileName());
    show_error(ProgramError{0, 0,
                            QString("cannot read %1: %2; check the path and its permissions")
                                .arg(path, file.errorString())
                                .toStdString()});
    return false;
  }
  return load_text(QString::fromUtf8(file.readAll()), QFileInfo(path).fileName());
}

bool ProgramPanel::load_text(const QString& text, const QString& name) {
  parsed_.reset();
  checked_.reset();
  ++program_generation_;
  ++generation_;
  checking_ = false;
  title_->setText(name);
  view_->set_program_text(text);
  const ParsedProgram parsed = parse_program(text.toStdString());
  if (!parsed) {
    show_error(parsed.error());
    emit previewChanged({});
    return false;
  }
  parsed_ = parsed.value();
  view_->show_error(0, 0);
  error_.clear();
  recheck();
  return true;
}

void ProgramPanel::recheck() {
  checked_.reset();
  if (!parsed_) return;
  ++generation_;
  checking_ = true;
  status_->setText(QString("Checking the program from %1 against the workspace, drive speeds "
                           "and forces…")
                       .arg(qt_text(describe_pose(start_)))
                       .toHtmlEscaped());
  update_buttons();
  if (watcher_.isRunning()) {
    queued_ = true;
    return;
  }
  running_generation_ = generation_;
  running_start_ = start_;
  watcher_.setFuture(QtConcurrent::run(planning_job(start_)));
}

std::function<ProgramCheck()> ProgramPanel::planning_job(const Pose& start) const {
  if (!parsed_) return {};
  return [program = *parsed_, start, machine = config_.machine, control = config_.control] {
    return plan_and_check(program, start, machine, control);
  };
}

void ProgramPanel::on_checked() {
  ProgramCheck c = watcher_.result();
  const std::uint64_t done = running_generation_;
  const Pose from = running_start_;
  if (queued_) {
    queued_ = false;
    running_generation_ = generation_;
    running_start_ = start_;
    watcher_.setFuture(QtConcurrent::run(planning_job(start_)));
  }
  if (done != generation_) return;  // the program, its start or the strategy changed since
  checking_ = false;
  emit previewChanged(c.path);
  if (!c.ok) {
    show_error(c.error);
    emit checked();
    return;
  }
  view_->show_error(0, 0);
  error_.clear();
  show_ok(QString("Ready: %1 segments, %2 s from %3; peak drive speed %4 m/s, force %5 N "
                  "(predicted).")
              .arg(c.segments.size())
              .arg(c.duration_s, 0, 'f', 2)
              .arg(qt_text(describe_pose(from)))
              .arg(c.verdict.peak_drive_speed, 0, 'f', 2)
              .arg(c.verdict.peak_drive_force, 0, 'f', 0));
  checked_start_ = from;
  checked_ = std::move(c);
  update_buttons();
  emit checked();
}

std::optional<std::vector<Segment>> ProgramPanel::checked_plan(const Pose& start) const {
  if (!checked_ || checking_ || (start - checked_start_).cwiseAbs().maxCoeff() >= 1e-7)
    return std::nullopt;
  return checked_->segments;
}

void ProgramPanel::set_start(const Pose& setpoint) {
  if ((setpoint - start_).cwiseAbs().maxCoeff() < 1e-7) return;
  start_ = setpoint;
  if (parsed_) recheck();
}

void ProgramPanel::set_strategy(Strategy strategy, double preload_N) {
  if (strategy == config_.control.strategy && preload_N == config_.control.preload) return;
  config_.control.strategy = strategy;
  config_.control.preload = preload_N;
  if (parsed_) recheck();
}

void ProgramPanel::show_error(const ProgramError& e) {
  error_ = qt_text(to_string(e));
  view_->show_error(e.line, e.column);
  status_->setText("<b style='color:#b00000'>Error:</b> " + error_.toHtmlEscaped());
  update_buttons();
}

void ProgramPanel::show_ok(const QString& text) { status_->setText(text.toHtmlEscaped()); }

QString ProgramPanel::error_text() const { return error_; }

double ProgramPanel::feed_override() const { return feed_->value() / 100.0; }

void ProgramPanel::show_progress(int line, ProgramState state) {
  view_->show_running_line(state == ProgramState::running || state == ProgramState::paused ? line
                                                                                           : 0);
  if (state != core_state_) {
    core_state_ = state;
    update_buttons();
  }
}

void ProgramPanel::set_commands_enabled(bool on) {
  commands_enabled_ = on;
  update_buttons();
}

void ProgramPanel::update_buttons() {
  const bool running = core_state_ == ProgramState::running;
  const bool paused = core_state_ == ProgramState::paused;
  run_start_->setEnabled(commands_enabled_ && parsed_ && checked_ && !checking_ &&
                         error_.isEmpty() && !running && !paused);
  pause_->setEnabled(commands_enabled_ && running);
  resume_->setEnabled(commands_enabled_ && paused);
  stop_->setEnabled(commands_enabled_ && (running || paused));
  feed_->setEnabled(commands_enabled_);
}

}  // namespace archi::console
