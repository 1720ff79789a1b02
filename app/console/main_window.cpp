#include "main_window.hpp"

#include <cmath>

#include <QCloseEvent>
#include <QDateTime>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QIcon>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QShortcut>
#include <QSplitter>
#include <QTabWidget>
#include <QTimer>
#include <QVBoxLayout>

#include "archi/program/plan_program.hpp"
#include "comparison_runner.hpp"
#include "comparison_view.hpp"
#include "force_gauges.hpp"
#include "jog_panel.hpp"
#include "live_plots.hpp"
#include "machine_link.hpp"
#include "mechanism_view.hpp"
#include "move_planner.hpp"
#include "plant_kind.hpp"
#include "program_panel.hpp"
#include "program_view.hpp"
#include "qt_text.hpp"
#include "state_bar.hpp"
#include "strategy_panel.hpp"
#include "work_offset_bar.hpp"

namespace archi::console {

PlotSample plot_sample(const TelemetrySample& s) {
  PlotSample p;
  p.time_s = s.time;
  p.force_N = s.drive_force;
  p.error_x_mm = s.error[0] * 1000.0;
  p.error_y_mm = s.error[1] * 1000.0;
  p.error_theta_deg = degrees(s.error[2]);
  p.internal_N = s.internal_force;
  return p;
}

MainWindow::MainWindow(const MachineConfig& config, MachineLink& link, QWidget* parent)
    : QMainWindow(parent), config_(config), link_(link) {
  setWindowTitle(QString("ARCHI console — core '%1'").arg(link.shm_name()));
  setWindowIcon(QIcon(":/icons/archi-console.png"));
  const double force_limit = config.machine.limits.drive_force;
  jog_ = new JogController(link_, this);
  comparison_runner_ = new ComparisonRunner(link_, this);
  // Every part has an object name: the console tests find them by it (tests/console).
  jog_->setObjectName("jogController");
  comparison_runner_->setObjectName("comparisonRunner");

  state_bar_ = new StateBar();
  jog_panel_ = new JogPanel(*jog_);
  planner_ = new MovePlanner(config);
  program_ = new ProgramPanel(config);
  strategy_ = new StrategyPanel(force_limit);
  strategy_->choose(config.control.strategy, config.control.preload);
  state_bar_->setObjectName("stateBar");
  jog_panel_->setObjectName("jogPanel");
  planner_->setObjectName("movePlanner");
  program_->setObjectName("programPanel");
  strategy_->setObjectName("strategyPanel");
  control_tabs_ = new QTabWidget();
  control_tabs_->setObjectName("controlTabs");
  control_tabs_->addTab(jog_panel_, "Jog");
  control_tabs_->addTab(planner_, "Move");
  control_tabs_->addTab(program_, "Program");
  control_tabs_->addTab(strategy_, "Strategy");
  control_tabs_->setMinimumWidth(360);
  control_tabs_->setMaximumWidth(460);

  mechanism_ = new MechanismView(config.machine, config.near);
  gauges_ = new ForceGauges(force_limit);
  plots_ = new LivePlots(force_limit, config.control.period);
  record_ = new QPushButton("● Record CSV…");
  record_->setCheckable(true);
  record_->setToolTip("Record every telemetry sample to a CSV file");
  record_text_ = new QLabel();
  gauges_->setObjectName("forceGauges");
  plots_->setObjectName("livePlots");
  record_->setObjectName("recordTelemetry");
  record_text_->setObjectName("recordText");
  plots_->add_control(record_);
  plots_->add_control(record_text_);

  work_offsets_ = new WorkOffsetBar();
  work_offsets_->setObjectName("workOffsetBar");
  auto* view = new QWidget();
  auto* view_layout = new QVBoxLayout(view);
  view_layout->setContentsMargins(0, 0, 0, 0);
  view_layout->addWidget(mechanism_, 1);
  view_layout->addWidget(work_offsets_);
  auto* top = new QWidget();
  auto* top_layout = new QHBoxLayout(top);
  top_layout->setContentsMargins(0, 0, 0, 0);
  top_layout->addWidget(view, 1);
  top_layout->addWidget(gauges_);
  auto* right = new QSplitter(Qt::Vertical);
  right->addWidget(top);
  right->addWidget(plots_);
  right->setStretchFactor(0, 4);
  right->setStretchFactor(1, 5);
  right->setSizes({400, 500});
  right->setChildrenCollapsible(false);
  auto* machine = new QSplitter(Qt::Horizontal);
  machine->addWidget(control_tabs_);
  machine->addWidget(right);
  machine->setStretchFactor(1, 1);
  machine->setChildrenCollapsible(false);

  comparison_view_ = new ComparisonView(*comparison_runner_,
                                        {[this](QString* why) -> std::function<ProgramCheck()> {
                                           auto job = program_->planning_job(kPaperMoveStart);
                                           if (!job) *why = "no program is loaded (Program tab)";
                                           return job;
                                         },
                                         [this] { return program_->program_generation(); }},
                                        config);
  comparison_view_->setObjectName("comparisonView");
  main_tabs_ = new QTabWidget();
  main_tabs_->setObjectName("mainTabs");
  main_tabs_->addTab(machine, "Machine");
  main_tabs_->addTab(comparison_view_, "Strategy comparison");

  auto* central = new QWidget();
  auto* layout = new QVBoxLayout(central);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addWidget(state_bar_);
  layout->addWidget(main_tabs_, 1);
  setCentralWidget(central);

  // E-stop: always reachable, from the button and from two keys anywhere in the application.
  for (const QKeySequence& key : {QKeySequence(Qt::Key_Escape), QKeySequence(Qt::Key_F1)}) {
    auto* shortcut = new QShortcut(key, this);
    shortcut->setContext(Qt::ApplicationShortcut);
    connect(shortcut, &QShortcut::activated, this, &MainWindow::estop);
  }
  connect(state_bar_, &StateBar::estopRequested, this, &MainWindow::estop);
  connect(state_bar_, &StateBar::enableRequested, this,
          [this] { link_.send(Command::make(CommandKind::enable)); });
  connect(state_bar_, &StateBar::homeRequested, this,
          [this] { link_.send(Command::make(CommandKind::home)); });
  connect(state_bar_, &StateBar::disableRequested, this,
          [this] { link_.send(Command::make(CommandKind::disable)); });
  connect(state_bar_, &StateBar::resetRequested, this,
          [this] { link_.send(Command::make(CommandKind::reset)); });
  connect(work_offsets_, &WorkOffsetBar::touchOffRequested, this,
          [this](int system, const Pose& offset) {
            link_.send(Command::set_work_offset(system, offset));
          });

  connect(planner_, &MovePlanner::previewChanged, this,
          [this](const std::vector<Pose>& path, const std::vector<FeedLimit>& limits,
                 const Pose& target, bool allowed) {
            move_preview_ = {path, limits, target, allowed};
            show_preview();
          });
  connect(planner_, &MovePlanner::goRequested, this, [this](const MovePlan& plan) {
    if (plan.program.empty()) {
      link_.send(Command::move(plan.target, plan.duration_s, plan.profile));
    } else {
      run_program(plan.program, 1.0);  // as planned: the fastest feed leaves no room above it
    }
  });
  connect(program_, &ProgramPanel::checked, this, &MainWindow::update_controls);
  connect(program_, &ProgramPanel::backplotChanged, mechanism_, &MechanismView::show_program);
  // A line picked in the program is highlighted on the backplot, and the other way round.
  connect(program_->view(), &ProgramView::lineSelected, mechanism_, &MechanismView::highlight_line);
  connect(mechanism_, &MechanismView::lineClicked, program_->view(), &ProgramView::select_line);
  connect(control_tabs_, &QTabWidget::currentChanged, this, &MainWindow::show_preview);
  connect(program_, &ProgramPanel::startRequested, this, &MainWindow::start_program);
  connect(program_, &ProgramPanel::pauseRequested, this,
          [this] { link_.send(Command::make(CommandKind::program_pause)); });
  connect(program_, &ProgramPanel::resumeRequested, this,
          [this] { link_.send(Command::make(CommandKind::program_resume)); });
  connect(program_, &ProgramPanel::stopRequested, this,
          [this] { link_.send(Command::make(CommandKind::program_stop)); });
  connect(program_, &ProgramPanel::singleBlockChanged, this,
          [this](bool on) { link_.send(Command::single_block(on)); });
  connect(program_, &ProgramPanel::feedOverrideChanged, this,
          [this](double r) { link_.send(Command::feed_override(r)); });
  connect(strategy_, &StrategyPanel::applyRequested, this,
          [this](Strategy s, double p) { link_.send(Command::select_strategy(s, p)); });
  connect(comparison_view_, &ComparisonView::runRequested, this, &MainWindow::run_comparison);
  connect(record_, &QPushButton::toggled, this, [this](bool on) {
    if (!on) {
      stop_recording();
      return;
    }
    const QString file = QFileDialog::getSaveFileName(
        this, "Record telemetry to",
        QString("archi-telemetry-%1.csv")
            .arg(QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss")),
        "CSV (*.csv)");
    QString error;
    if (file.isEmpty() || !start_recording(file, &error)) {
      const QSignalBlocker b(record_);
      record_->setChecked(false);
      if (!error.isEmpty()) state_bar_->show_message(error, true);
    }
  });
  connect(jog_, &JogController::message, this,
          [this](const QString& m) { state_bar_->show_message(m, false); });

  display_timer_ = new QTimer(this);
  display_timer_->setInterval(30);
  connect(display_timer_, &QTimer::timeout, this, &MainWindow::refresh_views);
  display_timer_->start();
  connect(&link_, &MachineLink::connectionChanged, this, &MainWindow::on_connection);
  connect(&link_, &MachineLink::telemetryArrived, this, &MainWindow::on_telemetry);
  connect(&link_, &MachineLink::statusChanged, this, &MainWindow::on_status);
  connect(&link_, &MachineLink::statusChanged, this, &MainWindow::close_when_at_rest);
  connect(&link_, &MachineLink::connectionChanged, this, &MainWindow::close_when_at_rest);
  connect(&link_, &MachineLink::commandAnswered, this, &MainWindow::on_command);
  on_connection(link_.connected());
}

MainWindow::~MainWindow() { stop_recording(); }

void MainWindow::show_preview() {
  const auto tab = static_cast<ControlTab>(control_tabs_->currentIndex());
  const Preview none;
  // The program's path is the backplot, always shown while a program is loaded.
  const Preview& p = tab == ControlTab::move ? move_preview_ : none;
  mechanism_->show_path(p.path, p.limits);
  mechanism_->show_target(p.target, p.allowed);
}

void MainWindow::set_offline_hint(const QString& hint) {
  offline_hint_ = hint;
  if (!link_.connected()) on_connection(false);
}

void MainWindow::show_control_tab(ControlTab tab) {
  control_tabs_->setCurrentIndex(static_cast<int>(tab));
}

void MainWindow::show_comparison(bool on) { main_tabs_->setCurrentIndex(on ? 1 : 0); }

bool MainWindow::commands_available() const { return link_.connected(); }

void MainWindow::estop() {
  link_.estop();  // first: the core sees it at its next tick, whatever else is queued
  jog_->stop("jog stopped: e-stop");
  if (!link_.connected()) {
    state_bar_->show_message(
        "E-STOP: no core is connected; the request is sent when one answers. Check the "
        "machine's hardware stop.",
        true);
    return;
  }
  state_bar_->show_message(
      "E-STOP: the core stops the machine and disables the drives; Reset when it is safe.", true);
}

void MainWindow::start_program() {
  const Pose from = from_wire(link_.status().setpoint);
  const CheckedProgram* checked = program_->checked_plan(from);
  if (checked == nullptr) {
    state_bar_->show_message(
        program_->checking()
            ? "the program is still being checked: Start again when it says Ready"
            : "the program is not checked from where the machine is: wait for Ready, then Start",
        true);
    program_->set_start(from);
    return;
  }
  run_program(checked->to_run, program_->feed_override());
}

void MainWindow::run_program(std::vector<Segment> segments, double feed_override) {
  link_.send_program(std::move(segments), this, start_when_loaded(feed_override));
}

void MainWindow::run_program(std::function<std::unique_ptr<SegmentSource>()> segments,
                             double feed_override) {
  link_.send_program(std::move(segments), this, start_when_loaded(feed_override));
}

std::function<void(const CommandReply&)> MainWindow::start_when_loaded(double feed_override) {
  return [this, estops = link_.estops(), feed_override](const CommandReply& loaded) {
    if (!loaded.accepted || link_.estops() != estops) return;  // refused, or E-STOP since
    link_.send(Command::feed_override(feed_override));
    link_.send(Command::make(CommandKind::program_start));
  };
}

bool MainWindow::run_comparison() {
  show_comparison(true);
  const bool simulated = plant_kind(link_.status()) != PlantKind::hardware;
  return comparison_view_->run(
      simulated, strategy_->chosen() == Strategy::two_arm ? strategy_->preload_N() : 0.0);
}

bool MainWindow::start_recording(const QString& path, QString* error) {
  if (!recorder_.start(path, error)) return false;
  record_text_->setText("recording to " + path);
  if (!record_->isChecked()) {
    const QSignalBlocker b(record_);
    record_->setChecked(true);
  }
  record_->setText("■ Stop recording");
  return true;
}

void MainWindow::stop_recording() {
  if (!recorder_.recording()) return;
  const QString path = recorder_.path();
  recorder_.stop();
  if (record_) {
    const QSignalBlocker b(record_);
    record_->setChecked(false);
    record_->setText("● Record CSV…");
    record_text_->setText(QString("%1 rows written to %2").arg(recorder_.rows()).arg(path));
  }
}

void MainWindow::on_connection(bool up) {
  if (!up) {
    jog_->stop("jog stopped: the core was lost");
    if (recorder_.recording()) {
      const QString path = recorder_.path();
      stop_recording();
      record_text_->setText(
          QString("core lost: recording ended; the %1 rows received up to the loss are in %2")
              .arg(recorder_.rows())
              .arg(path));
    }
    state_bar_->show_disconnected(offline_hint_.isEmpty()
                                      ? link_.down_reason()
                                      : offline_hint_ + " — " + link_.down_reason());
    mechanism_->show_no_state();
    work_offsets_->show_disconnected();
    last_state_.reset();
  }
  update_controls();
}

void MainWindow::on_telemetry() {
  const auto batch = link_.last_batch();
  for (const TelemetrySample& s : batch) plots_->append(plot_sample(s));
  if (recorder_.recording()) {
    if (recorder_.append(batch)) {
      record_text_->setText(QString("recording: %1 rows").arg(recorder_.rows()));
    } else {
      stop_recording();
      state_bar_->show_message(recorder_.error(), true);
    }
  }
  views_dirty_ = true;  // the gauges and the mechanism follow at the display rate
  const TelemetrySample& s = batch.back();
  const bool at_boundary = (s.flags & kJogAtBoundary) != 0;
  if (at_boundary && !jog_at_boundary_)
    state_bar_->show_message("jog held at the workspace boundary: jog back the other way", true);
  jog_at_boundary_ = at_boundary;
  if (s.state == CoreState::enabled || s.state == CoreState::disabled) {
    planner_->set_start(from_wire(s.desired));
    program_->set_start(from_wire(s.desired));
  }
}

void MainWindow::refresh_views() {
  if (!views_dirty_ || !link_.latest()) return;
  views_dirty_ = false;
  const TelemetrySample& s = *link_.latest();
  gauges_->show_forces(s.drive_force);
  mechanism_->show_state(from_wire(s.measured), from_wire(s.drive_position), from_wire(s.desired));
  program_->show_motion(s.feed, std::hypot(s.desired_velocity[0], s.desired_velocity[1]),
                        link_.status().spindle_on, link_.status().spindle_rpm);
  // At the display rate, not each status (100 a second): its pose changes with every one.
  if (link_.connected()) work_offsets_->show_status(link_.status());
}

void MainWindow::on_status() {
  const StatusSnapshot& s = link_.status();
  state_bar_->show_connected(link_.shm_name(), s, link_.dropped());
  strategy_->show_active(s.strategy, s.preload);
  planner_->set_strategy(s.strategy, s.preload);
  program_->set_strategy(s.strategy, s.preload);
  program_->set_work_offsets(s.work_offsets);
  program_->show_progress(s.program_line, s.program);
  program_->show_queue(s);
  program_->show_feed_limit(s.feed_limit);
  program_->show_single_block(s.single_block);
  mechanism_->show_program_progress(
      s.program_line, s.program == ProgramState::running || s.program == ProgramState::paused);
  if (last_state_ != s.state) {
    if (jog_->jogging() && s.state != CoreState::jogging && s.state != CoreState::enabled)
      jog_->stop(QString("jog stopped: the machine is %1").arg(qt_text(state_name(s.state))));
    last_state_ = s.state;
    update_controls();
  }
}

void MainWindow::on_command(CommandKind kind, const CommandReply& reply) {
  if (reply.accepted) return;
  state_bar_->show_message(
      QString("%1 refused: %2").arg(qt_text(command_name(kind)), qt_text(reply.message())), true);
}

void MainWindow::update_controls() {
  const bool up = link_.connected();
  const CoreState state = up ? link_.status().state : CoreState::disabled;
  const bool enabled = up && state == CoreState::enabled;
  jog_panel_->set_commands_enabled(up && (enabled || state == CoreState::jogging));
  planner_->set_commands_enabled(enabled);
  program_->set_commands_enabled(up && (enabled || state == CoreState::moving));
  strategy_->set_commands_enabled(up && state != CoreState::fault);
  comparison_view_->set_commands_enabled(up && (enabled || comparison_runner_->running()));
}

bool MainWindow::machine_in_motion() const {
  if (jog_->jogging()) return true;
  if (!link_.connected()) return false;
  const StatusSnapshot& s = link_.status();
  return s.state == CoreState::moving || s.state == CoreState::jogging ||
         s.state == CoreState::stopping || s.program == ProgramState::running ||
         s.program == ProgramState::paused;
}

void MainWindow::close_when_at_rest() {
  if (!closing_) return;
  const bool deadline = close_clock_.elapsed() > kCloseStop_ms;
  if (machine_in_motion() && !deadline) return;
  if (machine_in_motion()) {  // the stop did not come: stop it hard rather than leave it
    link_.estop();
    state_bar_->show_message("the machine did not stop in time: E-STOP, then closing", true);
  }
  close_ready_ = true;
  close();
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!close_ready_ && machine_in_motion()) {
    event->ignore();
    if (closing_) return;  // already stopping, closes at rest
    QMessageBox ask(QMessageBox::Warning, "Close the console?",
                    "The machine is moving. Stop it and close?", QMessageBox::NoButton, this);
    ask.setObjectName("closeWhileMoving");
    ask.setInformativeText(
        "Closing the console without stopping would leave the motion without anyone "
        "watching it. Stop and close stops it along its path (a jog at once), waits until "
        "the machine is at rest, then closes.");
    QPushButton* stop = ask.addButton("Stop and close", QMessageBox::AcceptRole);
    ask.addButton(QMessageBox::Cancel);
    ask.setDefaultButton(stop);
    ask.exec();
    if (ask.clickedButton() != stop) return;
    jog_->stop("jog stopped: the console is closing");
    if (link_.connected() && link_.status().state != CoreState::jogging)
      link_.send(Command::make(CommandKind::program_stop));
    closing_ = true;
    close_clock_.start();
    state_bar_->show_message("stopping the machine before closing…", false);
    return;
  }
  jog_->stop("jog stopped: the console is closing");
  comparison_runner_->cancel("the console is closing");
  stop_recording();
  QMainWindow::closeEvent(event);
}

}  // namespace archi::console
