#include "program_panel.hpp"

#include <QCheckBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenu>
#include <QProgressBar>
#include <QPushButton>
#include <QSlider>
#include <QTimer>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

#include "feed_limits.hpp"
#include "live_text.hpp"
#include "mechanism_view.hpp"
#include "move_planner.hpp"
#include "program_feed_plot.hpp"
#include "program_view.hpp"
#include "qt_text.hpp"

namespace archi::console {

namespace {

/// Reads (when `path` is given) or takes `utf8`, indexes its lines and parses it, telling its
/// progress in ‰ and giving up when `cancel` is set.
LoadedProgram read_and_parse(const QString& path, QByteArray utf8, const std::atomic<bool>& cancel,
                             std::atomic<int>& permille) {
  LoadedProgram r;
  if (!path.isEmpty()) {
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly)) {
      r.error = ProgramError{0, 0,
                             QString("cannot read %1: %2; check the path and its permissions")
                                 .arg(path, file.errorString())
                                 .toStdString()};
      r.text = ProgramText::index({});
      return r;
    }
    utf8 = file.readAll();
  }
  r.text = ProgramText::index(std::move(utf8));
  // Parsed through to its end for its errors, each block dropped once read: the checks parse
  // the lines again as they plan them.
  constexpr std::size_t kProgressBlocks = 4096;
  const double lines = std::max(1, r.text->lines());
  const BlockSource blocks = blocks_from_text(r.text->view());
  for (std::size_t n = 1;; ++n) {
    const ProgramResult<std::optional<Block>> block = blocks();
    if (!block) {
      r.error = block.error();
      break;
    }
    if (!*block) {
      r.parsed = true;
      break;
    }
    if (n % kProgressBlocks != 0) continue;
    permille.store(static_cast<int>(1000.0 * (*block)->line / lines), std::memory_order_relaxed);
    if (cancel.load(std::memory_order_relaxed)) break;
  }
  if (cancel.load()) {
    r.parsed = false;
    r.cancelled = true;
  }
  return r;
}

}  // namespace

ProgramPanel::ProgramPanel(const MachineConfig& config, QWidget* parent)
    : QWidget(parent), config_(config), start_(kPaperMoveStart) {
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
  feed_plot_ = new ProgramFeedPlot();
  layout->addWidget(feed_plot_);
  auto* load_row = new QHBoxLayout();
  load_progress_ = new QProgressBar();
  load_progress_->setObjectName("loadProgress");
  load_progress_->setRange(0, 1000);
  load_progress_->setFormat("parsing %p %");
  cancel_load_ = new QPushButton("Cancel");
  cancel_load_->setObjectName("cancelLoad");
  cancel_load_->setToolTip("Stop reading this program; nothing stays loaded");
  load_row->addWidget(load_progress_, 1);
  load_row->addWidget(cancel_load_);
  layout->addLayout(load_row);
  load_progress_->hide();
  cancel_load_->hide();
  load_timer_ = new QTimer(this);
  load_timer_->setInterval(50);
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
  run_from_ = new QPushButton("Run from line");
  run_from_->setToolTip(
      "Load the program from the selected line: a rapid approach to where that line starts, "
      "checked like any move, then the rest of the program; Start runs it");
  run->addWidget(run_from_, 0, 4);
  run->addWidget(new QLabel("Feed"), 1, 0);
  feed_ = new QSlider(Qt::Horizontal);
  feed_->setObjectName("feedOverride");
  feed_->setRange(0, static_cast<int>(std::lround(100.0 * kMaxFeedOverride)));
  feed_->setValue(100);
  feed_->setPageStep(10);
  feed_->setToolTip(
      "Feed override, 0 to 150 %. Above 100 % the core runs at most what the motion's plan "
      "check covered within the drive limits; the label shows it when that is less.");
  run->addWidget(feed_, 1, 1, 1, 2);
  feed_text_ = new QLabel("100 %");
  run->addWidget(feed_text_, 1, 3);
  single_block_ = new QCheckBox("Single block");
  single_block_->setObjectName("singleBlock");
  single_block_->setToolTip(
      "The program pauses at rest where each block (line) ends, along its path; Resume runs the "
      "next block. Takes effect at once, also while a program runs.");
  run->addWidget(single_block_, 1, 4);
  time_optimal_ = new QCheckBox("Time-optimal feed");
  time_optimal_->setObjectName("timeOptimalFeed");
  time_optimal_->setToolTip(
      "As fast as the drives' speed and force limits allow under the strategy, never faster "
      "than each line's F (G0: the rapid speed), leaving room for a pause or a stop anywhere. "
      "Off: F, slowed only where a drive needs it. Default: [motion] feed_planning.");
  time_optimal_->setChecked(config_.path.feed_planning == FeedPlanning::time_optimal);
  run->addWidget(time_optimal_, 3, 0, 1, 5);
  motion_ = new LiveText(1);
  motion_->setObjectName("motionText");
  run->addWidget(motion_, 2, 0, 1, 5);
  queue_ = new LiveText(1);
  queue_->setObjectName("programQueue");
  run->addWidget(queue_, 4, 0, 1, 5);
  layout->addLayout(run);

  connect(open_, &QPushButton::clicked, this, [this] {
    const QString file =
        QFileDialog::getOpenFileName(this, "Open a machining program", QString(),
                                     "G-code (*.ngc *.nc *.gcode *.txt);;All files (*)");
    if (!file.isEmpty()) load_file(file);
  });
  connect(run_start_, &QPushButton::clicked, this, &ProgramPanel::startRequested);
  connect(run_from_, &QPushButton::clicked, this, [this] {
    if (view_->selected_line() > 0)
      set_from_line(view_->selected_line());
    else
      status_->setText("Select the line to run from (a click in the program), then Run from line.");
  });
  view_->setContextMenuPolicy(Qt::CustomContextMenu);
  connect(view_, &QWidget::customContextMenuRequested, this, [this](const QPoint& at) {
    const QModelIndex index = view_->indexAt(at);
    QMenu menu(this);
    if (index.isValid()) {
      const int line = index.row() + 1;
      menu.addAction(QString("Run from line %1").arg(line), this,
                     [this, line] { set_from_line(line); })
          ->setEnabled(program_ != nullptr);
    }
    menu.addAction("Run the whole program", this, [this] { set_from_line(0); })
        ->setEnabled(from_line_ > 0);
    menu.exec(view_->viewport()->mapToGlobal(at));
  });
  connect(pause_, &QPushButton::clicked, this, &ProgramPanel::pauseRequested);
  connect(single_block_, &QCheckBox::clicked, this, &ProgramPanel::singleBlockChanged);
  connect(time_optimal_, &QCheckBox::toggled, this, [this](bool on) {
    config_.path.feed_planning = on ? FeedPlanning::time_optimal : FeedPlanning::programmed;
    recheck();
  });
  connect(resume_, &QPushButton::clicked, this, &ProgramPanel::resumeRequested);
  connect(stop_, &QPushButton::clicked, this, &ProgramPanel::stopRequested);
  connect(feed_, &QSlider::valueChanged, this, [this](int v) {
    show_feed();
    emit feedOverrideChanged(v / 100.0);
  });
  connect(&watcher_, &QFutureWatcher<CheckedProgram>::finished, this, &ProgramPanel::on_checked);
  connect(load_timer_, &QTimer::timeout, this, &ProgramPanel::show_load_progress);
  connect(cancel_load_, &QPushButton::clicked, this, &ProgramPanel::cancel_loading);
  connect(&load_watcher_, &QFutureWatcher<LoadedProgram>::finished, this, [this] {
    load_timer_->stop();
    load_progress_->hide();
    cancel_load_->hide();
    LoadedProgram r = load_watcher_.result();
    if (load_generation_ != program_generation_) return;  // another load began since
    if (r.cancelled) return;
    finish_load(std::move(r));
  });
  update_buttons();
}

ProgramPanel::~ProgramPanel() {
  if (load_cancel_) load_cancel_->store(true);
  if (wanted_generation_) wanted_generation_->store(0);
  load_watcher_.waitForFinished();
  watcher_.waitForFinished();
}

bool ProgramPanel::loading() const {
  return load_watcher_.isRunning() && load_cancel_ && !*load_cancel_;
}

void ProgramPanel::cancel_loading() {
  if (!load_watcher_.isRunning() || !load_cancel_ || *load_cancel_) return;
  load_cancel_->store(true);
  load_timer_->stop();
  load_progress_->hide();
  cancel_load_->hide();
  ++program_generation_;  // whatever comes back is dropped
  view_->set_program(ProgramText::index({}));
  show_error(ProgramError{0, 0, "loading cancelled: nothing is loaded; open the program again"});
  emit loadFinished(false);
}

void ProgramPanel::show_load_progress() {
  if (!load_permille_) return;
  load_progress_->setValue(load_permille_->load());
}

void ProgramPanel::begin_load(const QString& name) {
  if (load_cancel_) load_cancel_->store(true);  // a load under way is dropped
  program_.reset();
  checked_.reset();
  from_line_ = 0;
  ++program_generation_;
  ++generation_;
  if (wanted_generation_) wanted_generation_->store(generation_);
  checking_ = false;
  title_->setText(name);
  emit backplotChanged(Backplot{});
  feed_plot_->show_feed({}, false);
}

void ProgramPanel::start_background_load(
    std::function<LoadedProgram(const std::atomic<bool>&, std::atomic<int>&)> job) {
  load_cancel_ = std::make_shared<std::atomic<bool>>(false);
  load_permille_ = std::make_shared<std::atomic<int>>(0);
  load_generation_ = program_generation_;
  view_->set_program(ProgramText::index({}));
  view_->show_error(0, 0);
  error_.clear();
  status_->setText("Reading and parsing the program…");
  load_progress_->setValue(0);
  load_progress_->show();
  cancel_load_->show();
  load_timer_->start();
  update_buttons();
  load_watcher_.setFuture(
      QtConcurrent::run([job = std::move(job), cancel = load_cancel_, permille = load_permille_] {
        return job(*cancel, *permille);
      }));
}

bool ProgramPanel::finish_load(LoadedProgram loaded) {
  view_->set_program(loaded.text);
  if (!loaded.parsed) {
    show_error(loaded.error);
    emit loadFinished(false);
    return false;
  }
  program_ = std::move(loaded.text);
  view_->show_error(0, 0);
  error_.clear();
  recheck();
  emit loadFinished(true);
  return true;
}

bool ProgramPanel::load_file(const QString& path) {
  QFile file(path);
  begin_load(QFileInfo(path).fileName());
  if (!file.open(QIODevice::ReadOnly)) {
    view_->set_program(ProgramText::index({}));
    show_error(ProgramError{0, 0,
                            QString("cannot read %1: %2; check the path and its permissions")
                                .arg(path, file.errorString())
                                .toStdString()});
    emit loadFinished(false);
    return false;
  }
  if (file.size() > kBackgroundBytes) {
    file.close();
    start_background_load([path](const std::atomic<bool>& cancel, std::atomic<int>& permille) {
      return read_and_parse(path, {}, cancel, permille);
    });
    return true;
  }
  std::atomic<bool> never(false);
  std::atomic<int> permille(0);
  return finish_load(read_and_parse({}, file.readAll(), never, permille));
}

bool ProgramPanel::load_text(const QString& text, const QString& name) {
  begin_load(name);
  QByteArray utf8 = text.toUtf8();
  if (utf8.size() > kBackgroundBytes) {
    start_background_load(
        [utf8 = std::move(utf8)](const std::atomic<bool>& cancel, std::atomic<int>& permille) {
          return read_and_parse({}, utf8, cancel, permille);
        });
    return true;
  }
  std::atomic<bool> never(false);
  std::atomic<int> permille(0);
  return finish_load(read_and_parse({}, std::move(utf8), never, permille));
}

bool ProgramPanel::Inputs::operator==(const Inputs& o) const {
  return program == o.program && from_line == o.from_line && start == o.start &&
         strategy == o.strategy && preload_N == o.preload_N && feed == o.feed &&
         offsets == o.offsets;
}

ProgramPanel::Inputs ProgramPanel::inputs() const {
  return {program_generation_,
          from_line_,
          start_,
          config_.control.strategy,
          config_.control.preload,
          config_.path.feed_planning,
          offsets_};
}

void ProgramPanel::recheck() {
  checked_.reset();
  if (!program_) return;
  ++generation_;
  const Inputs now = inputs();
  for (const auto& [known, result] : remembered_) {
    if (!(known == now)) continue;
    if (wanted_generation_) wanted_generation_->store(generation_);  // one under way is stale
    queued_ = false;
    show_checked(result, start_);  // checked before: the same result, at once
    return;
  }
  checking_ = true;
  status_->setText(QString("Checking the program%1 from %2 against the workspace, drive speeds "
                           "and forces…")
                       .arg(from_line_text(), qt_text(describe_pose(start_)))
                       .toHtmlEscaped());
  update_buttons();
  if (watcher_.isRunning()) {
    queued_ = true;
    if (wanted_generation_) wanted_generation_->store(generation_);  // cancels the old one
    return;
  }
  running_generation_ = generation_;
  running_start_ = start_;
  start_check();
}

void ProgramPanel::start_check() {
  if (!wanted_generation_) wanted_generation_ = std::make_shared<std::atomic<std::uint64_t>>(0);
  wanted_generation_->store(generation_);
  running_inputs_ = inputs();
  ++checks_run_;
  auto job = [program = program_, line = from_line_, start = start_, config = config_,
              offsets = offsets_, wanted = wanted_generation_, mine = generation_] {
    return check_program(program, line, start, config, offsets,
                         [wanted, mine] { return wanted->load() != mine; });
  };
  watcher_.setFuture(QtConcurrent::run(std::move(job)));
}

std::function<ProgramCheck()> ProgramPanel::planning_job(const Pose& start) const {
  if (!program_) return {};
  return [text = program_, line = from_line_, start, config = config_, offsets = offsets_] {
    // The comparison plans the program whole and keeps every segment to simulate: its blocks
    // are parsed whole for it too, and freed when the job ends.
    const ParsedProgram program = parse_program(text->view());
    if (!program) {
      ProgramCheck c;
      c.error = program.error();
      return c;
    }
    return check_from_line(program.value(), line, start, config, offsets, false);
  };
}

void ProgramPanel::on_checked() {
  CheckedProgram c = watcher_.result();
  const std::uint64_t done = running_generation_;
  const Pose from = running_start_;
  const Inputs checked_inputs = running_inputs_;
  if (queued_) {
    queued_ = false;
    if (program_) {
      running_generation_ = generation_;
      running_start_ = start_;
      start_check();
    }
  }
  if (done != generation_) return;          // the program, its start or the strategy changed since
  if (c.segments <= kRememberedSegments) {  // not cancelled: it is of generation_
    remembered_.emplace_front(checked_inputs, c);
    if (remembered_.size() > 2) remembered_.pop_back();
  }
  show_checked(std::move(c), from);
}

void ProgramPanel::show_checked(CheckedProgram c, const Pose& from) {
  checking_ = false;
  emit backplotChanged(c.backplot);
  feed_plot_->show_feed(c.feed, c.time_optimal, c.backplot.limits);
  if (!c.ok) {
    show_error(c.error);
    emit checked();
    return;
  }
  view_->show_error(0, 0);
  error_.clear();
  const NearStretch* near = nearest(c.backplot.near);
  show_ok(QString("Ready%1: %2 segments, %3 s%7 from %4; peak drive speed %5 m/s, force %6 N "
                  "(predicted)%8%9.")
              .arg(from_line_text())
              .arg(c.segments)
              .arg(c.duration_s, 0, 'f', 2)
              .arg(qt_text(describe_pose(from)))
              .arg(c.verdict.peak_drive_speed, 0, 'f', 2)
              .arg(c.verdict.peak_drive_force, 0, 'f', 0)
              .arg(c.time_optimal ? " at the time-optimal feed" : "")
              .arg(c.backplot.limits.empty()
                       ? QString()
                       : "; the feed is " +
                             describe_limit_shares(length_limit_shares(c.backplot.limits)))
              .arg(near ? QString("; within the workspace margin at line %1: %2%3")
                              .arg(near->line)
                              .arg(near->what)
                              .arg(c.backplot.near_dropped > 0
                                       ? QString(" (the %1 nearest stretches drawn, %2 more not)")
                                             .arg(c.backplot.near.size())
                                             .arg(c.backplot.near_dropped)
                                       : QString())
                        : QString()));
  checked_start_ = from;
  checked_ = std::move(c);
  update_buttons();
  emit checked();
}

const CheckedProgram* ProgramPanel::checked_plan(const Pose& start) const {
  if (!checked_ || checking_ || (start - checked_start_).cwiseAbs().maxCoeff() >= 1e-7)
    return nullptr;
  return &*checked_;
}

void ProgramPanel::set_start(const Pose& setpoint) {
  if ((setpoint - start_).cwiseAbs().maxCoeff() < 1e-7) return;
  start_ = setpoint;
  if (program_) recheck();
}

void ProgramPanel::set_from_line(int line) {
  if (!program_ || line < 0 || line == from_line_) return;
  from_line_ = line;
  recheck();
}

QString ProgramPanel::from_line_text() const {
  return from_line_ > 0 ? QString(" from line %1").arg(from_line_) : QString();
}

void ProgramPanel::set_strategy(Strategy strategy, double preload_N) {
  if (strategy == config_.control.strategy && preload_N == config_.control.preload) return;
  config_.control.strategy = strategy;
  config_.control.preload = preload_N;
  if (program_) recheck();
}

void ProgramPanel::set_work_offsets(const WorkOffsets& offsets) {
  if (offsets == offsets_) return;
  offsets_ = offsets;
  if (program_) recheck();
}

void ProgramPanel::show_error(const ProgramError& e) {
  error_ = qt_text(to_string(e));
  view_->show_error(e.line, e.column);
  status_->setText("<b style='color:#b00000'>Error:</b> " + error_.toHtmlEscaped());
  update_buttons();
}

QString ProgramPanel::status_text() const { return status_->text(); }

void ProgramPanel::show_ok(const QString& text) { status_->setText(text.toHtmlEscaped()); }

QString ProgramPanel::error_text() const { return error_; }

double ProgramPanel::feed_override() const { return feed_->value() / 100.0; }

void ProgramPanel::show_single_block(bool on) {
  if (single_block_->isChecked() != on) single_block_->setChecked(on);
}

void ProgramPanel::show_feed_limit(double limit) {
  if (limit == feed_limit_) return;
  feed_limit_ = limit;
  show_feed();
}

void ProgramPanel::show_feed() {
  const int asked = feed_->value();
  const int granted = static_cast<int>(std::lround(100.0 * feed_limit_));
  feed_text_->setText(asked > granted
                          ? QString("%1 % (runs %2 %: drive limits)").arg(asked).arg(granted)
                          : QString("%1 %").arg(asked));
}
void ProgramPanel::show_motion(double achieved_feed, double path_speed_m_s, bool spindle_on,
                               double spindle_rpm) {
  motion_->set_text(
      QString("achieved %1 % · %2 mm/min · spindle %3")
          .arg(fixed(100.0 * achieved_feed, 0), fixed(path_speed_m_s * 60000.0, 0),
               spindle_on ? QString("on, %1 rpm").arg(fixed(spindle_rpm, 0)) : QString("off")),
      "The rate at which the trajectory is followed (the feed override, ramped by the core) "
      "and the nacelle's speed along the path; the spindle as the running program commands "
      "it (M3/M5, S).");
}

QString ProgramPanel::motion_text() const { return motion_->text(); }

void ProgramPanel::show_queue(const StatusSnapshot& s) {
  const bool running = s.program == ProgramState::running || s.program == ProgramState::paused;
  const int ahead = running ? s.program_checked - std::max(s.program_segment, 0) : 0;
  QString text;
  if (running && s.program_more && ahead <= 1)
    text =
        QString("HOLDING: waiting for the program's next part · held %1×").arg(s.program_starved);
  else if (running)
    text = QString("core queue %1 of %2 segments%3 · held %4×")
               .arg(ahead)
               .arg(s.program_capacity)
               .arg(s.program_more ? " · streaming" : "")
               .arg(s.program_starved);
  else
    text = QString("core queue %1 segments: a longer program streams while it runs")
               .arg(s.program_capacity);
  queue_->set_text(text,
                   "The checked segments the core holds ahead of the running one. A program "
                   "longer than the queue is sent in parts while it runs; if a part comes too "
                   "late the machine slows to a hold along the path and goes on when it "
                   "arrives (counted here).");
}

QString ProgramPanel::queue_text() const { return queue_->text(); }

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
  run_start_->setEnabled(commands_enabled_ && program_ && checked_ && !checking_ &&
                         error_.isEmpty() && !running && !paused);
  pause_->setEnabled(commands_enabled_ && running);
  resume_->setEnabled(commands_enabled_ && paused);
  stop_->setEnabled(commands_enabled_ && (running || paused));
  run_from_->setEnabled(program_ && !running && !paused);
  feed_->setEnabled(commands_enabled_);
  single_block_->setEnabled(commands_enabled_);
}

}  // namespace archi::console
