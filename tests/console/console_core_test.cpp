// The console against a real archi-rtcore with the simulated plant: every action goes
// through the protocol, and what the tests see is what the core did.
#include <QCheckBox>
#include <QDir>
#include <QFile>
#include <QKeyEvent>
#include <QPushButton>
#include <QRadioButton>
#include <QSlider>
#include <QTemporaryDir>
#include <QTest>
#include <QTextStream>
#include <cmath>
#include <set>

#include "archi/protocol/command.hpp"
#include "comparison_runner.hpp"
#include "comparison_view.hpp"
#include "console_widgets.hpp"
#include "core_under_test.hpp"
#include "jog_panel.hpp"
#include "live_plots.hpp"
#include "move_planner.hpp"
#include "program_panel.hpp"
#include "program_view.hpp"
#include "qt_test_app.hpp"
#include "state_bar.hpp"
#include "strategy_panel.hpp"

namespace archi::console::testing {
namespace {

class Console : public ConsoleOnCore {};

void send_key(QWidget* to, QEvent::Type type, int key, bool auto_repeat) {
  QKeyEvent e(type, key, Qt::NoModifier, QString(), auto_repeat);
  QApplication::sendEvent(to, &e);
}

TEST_F(Console, ConnectsShowsTheCoreAndEnables) {
  StateBar* const bar = widget<StateBar>(*window_, "stateBar");
  EXPECT_TRUE(bar->connection_text().contains("CONNECTED"));
  EXPECT_TRUE(bar->connection_text().contains(core_->shm_name()));
  EXPECT_EQ(status().state, CoreState::disabled);
  EXPECT_FALSE(widget<MovePlanner>(*window_, "movePlanner")->go_button()->isEnabled())
      << "no move while disabled";
  enable();
  wait_until([&] { return bar->state_text().contains("ENABLED"); }, 500);
  EXPECT_TRUE(bar->state_text().contains("ENABLED"));
  EXPECT_TRUE(bar->disable_button()->isEnabled());
  EXPECT_TRUE(status().drives_enabled);
}

TEST_F(Console, ContinuousJogByButtonMovesWhileHeldAndStopsOnRelease) {
  JogController* const controller = widget<JogController>(*window_, "jogController");
  enable();
  window_->show_control_tab(MainWindow::ControlTab::jog);
  QPushButton* plus_x = widget<JogPanel>(*window_, "jogPanel")->button(JogAxis::x, +1);
  ASSERT_TRUE(wait_until([&] { return plus_x->isEnabled(); }, 1000));
  const Pose x0 = measured();
  const auto sent0 = controller->jog_commands_sent();
  QTest::mousePress(plus_x, Qt::LeftButton);
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::jogging; }, 500));
  pump(400);
  const Pose x1 = measured();
  QTest::mouseRelease(plus_x, Qt::LeftButton);
  ASSERT_TRUE(wait_at_rest(2000));
  pump(100);
  const Pose x2 = measured();
  EXPECT_GT(x1.x() - x0.x(), 0.005) << "moved while held";
  EXPECT_NEAR(x1.y(), x0.y(), 0.0005) << "only x";
  EXPECT_LT(x2.x() - x1.x(), 0.005) << "stopped after release";
  const auto renewals = controller->jog_commands_sent() - sent0;
  EXPECT_GE(renewals, 4u) << "the lease is renewed on a timer while held";
  EXPECT_LE(renewals, 20u);
}

TEST_F(Console, KeyAutoRepeatNeverFloodsTheCore) {
  JogController* const controller = widget<JogController>(*window_, "jogController");
  enable();
  window_->show_control_tab(MainWindow::ControlTab::jog);
  window_->activateWindow();
  ASSERT_TRUE(wait_until([&] { return window_->isActiveWindow(); }, 2000));
  const Pose x0 = measured();
  const auto sent0 = controller->jog_commands_sent();
  const auto accepted0 = status().commands_accepted;
  send_key(window_.get(), QEvent::KeyPress, Qt::Key_Up, false);
  const int repeats = 100;
  QElapsedTimer held;
  held.start();
  for (int i = 0; i < repeats; ++i) {  // the OS repeating a held key
    send_key(window_.get(), QEvent::KeyRelease, Qt::Key_Up, true);
    send_key(window_.get(), QEvent::KeyPress, Qt::Key_Up, true);
    pump(4);
  }
  const Pose x1 = measured();
  send_key(window_.get(), QEvent::KeyRelease, Qt::Key_Up, false);
  const auto held_ms = static_cast<std::uint64_t>(held.elapsed());
  ASSERT_TRUE(wait_at_rest(2000));
  EXPECT_GT(x1.y() - x0.y(), 0.005) << "Up jogs +y while the key is held";
  const auto sent = controller->jog_commands_sent() - sent0;
  EXPECT_LE(sent, held_ms / JogController::kRenew_ms + 4)
      << repeats << " auto-repeats in " << held_ms << " ms";
  EXPECT_LT(sent, static_cast<std::uint64_t>(repeats)) << "fewer commands than key events";
  EXPECT_LE(status().commands_accepted - accepted0, sent);
}

TEST_F(Console, IncrementalJogMovesExactlyOneStep) {
  JogController* const controller = widget<JogController>(*window_, "jogController");
  JogPanel* const jog_panel = widget<JogPanel>(*window_, "jogPanel");
  enable();
  window_->show_control_tab(MainWindow::ControlTab::jog);
  jog_panel->incremental_button()->click();
  ASSERT_EQ(controller->mode(), JogMode::incremental);
  const Pose p0 = setpoint();
  QPushButton* plus_y = jog_panel->button(JogAxis::y, +1);
  QTest::mouseClick(plus_y, Qt::LeftButton);
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::moving; }, 1000));
  ASSERT_TRUE(wait_at_rest(3000));
  const Pose p1 = setpoint();
  EXPECT_NEAR(p1.y() - p0.y(), 0.001, 1e-9) << "the default step is 1 mm";
  EXPECT_NEAR(p1.x(), p0.x(), 1e-9);
  QTest::mouseClick(jog_panel->button(JogAxis::theta, -1), Qt::LeftButton);
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::moving; }, 1000));
  ASSERT_TRUE(wait_at_rest(3000));
  EXPECT_NEAR(setpoint().z() - p1.z(), -radians(1.0), 1e-9) << "the default θ step is 1°";
  EXPECT_EQ(controller->step_commands_sent(), 2u);
}

TEST_F(Console, SwitchingModeMidJogStopsIt) {
  JogPanel* const jog_panel = widget<JogPanel>(*window_, "jogPanel");
  enable();
  window_->show_control_tab(MainWindow::ControlTab::jog);
  QPushButton* plus_x = jog_panel->button(JogAxis::x, +1);
  QTest::mousePress(plus_x, Qt::LeftButton);
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::jogging; }, 500));
  pump(200);
  jog_panel->incremental_button()->click();  // the button is still held
  EXPECT_FALSE(widget<JogController>(*window_, "jogController")->jogging());
  ASSERT_TRUE(wait_at_rest(1000));
  const Pose a = measured();
  pump(300);
  EXPECT_LT(std::abs(measured().x() - a.x()), 0.0005) << "the machine stays stopped";
  QTest::mouseRelease(plus_x, Qt::LeftButton);
}

TEST_F(Console, LeavingTheJogTabStopsAJog) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::jog);
  QPushButton* plus_theta = widget<JogPanel>(*window_, "jogPanel")->button(JogAxis::theta, +1);
  QTest::mousePress(plus_theta, Qt::LeftButton);
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::jogging; }, 500));
  pump(150);
  window_->show_control_tab(MainWindow::ControlTab::move);  // another mode of operation
  EXPECT_FALSE(widget<JogController>(*window_, "jogController")->jogging());
  ASSERT_TRUE(wait_at_rest(1000));
  const Pose a = measured();
  pump(300);
  EXPECT_LT(std::abs(measured().z() - a.z()), radians(0.05)) << "θ stays put";
  QTest::mouseRelease(plus_theta, Qt::LeftButton);
}

TEST_F(Console, FocusLossStopsAJog) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::jog);
  window_->activateWindow();
  ASSERT_TRUE(wait_until([&] { return window_->isActiveWindow(); }, 2000));
  QPushButton* minus_x = widget<JogPanel>(*window_, "jogPanel")->button(JogAxis::x, -1);
  QTest::mousePress(minus_x, Qt::LeftButton);
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::jogging; }, 500));
  pump(200);
  QWidget other;
  other.resize(200, 100);
  other.show();
  other.activateWindow();
  ASSERT_TRUE(wait_until([&] { return !window_->isActiveWindow(); }, 2000));
  EXPECT_TRUE(wait_until(
      [&] { return !widget<JogController>(*window_, "jogController")->jogging(); }, 100));
  ASSERT_TRUE(wait_at_rest(1000));
  EXPECT_TRUE(widget<StateBar>(*window_, "stateBar")->message_text().contains("focus"));
  const Pose a = measured();
  pump(300);
  EXPECT_LT(std::abs(measured().x() - a.x()), 0.0005);
  QTest::mouseRelease(minus_x, Qt::LeftButton);
}

TEST_F(Console, ThePapersMoveFeedsEveryTickToThePlots) {
  LivePlots* const plots = widget<LivePlots>(*window_, "livePlots");
  enable();
  std::uint64_t first_tick = 0, last_tick = 0;
  const auto received0 = plots->samples_received();
  QObject::connect(link_.get(), &MachineLink::telemetryArrived, [&] {
    const auto batch = link_->last_batch();
    if (first_tick == 0) first_tick = batch.front().tick;
    last_tick = batch.back().tick;
  });
  MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
  planner->set_profile(Profile::sine_ramp);
  planner->set_duration(kPaperMoveDuration);
  planner->set_target(kPaperMoveEnd);
  ASSERT_TRUE(wait_until([&] { return planner->plan().has_value(); }, 5000))
      << planner->verdict().toStdString();  // checked in the background
  ASSERT_TRUE(planner->go_button()->isEnabled());
  planner->go_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::moving; }, 1000));
  ASSERT_TRUE(wait_at_rest(3000)) << state_name(status().state) << ": " << status().fault_message();
  pump(200);
  EXPECT_LT((measured() - kPaperMoveEnd).head<2>().norm(), 0.0005);
  EXPECT_EQ(link_->dropped(), 0u);
  ASSERT_GT(last_tick, first_tick + 1000);
  EXPECT_EQ(plots->samples_received() - received0, last_tick - first_tick + 1)
      << "one plotted sample per control tick";
}

TEST_F(Console, EstopKeyStopsTheMachineAndLatches) {
  MovePlanner* const planner = widget<MovePlanner>(*window_, "movePlanner");
  enable();
  planner->set_duration(3.0);
  planner->set_profile(Profile::quintic);
  planner->set_target(kPaperMoveEnd);
  ASSERT_TRUE(wait_until([&] { return planner->plan().has_value(); }, 5000));
  planner->go_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::moving; }, 1000));
  pump(500);
  QTest::keyClick(planner, Qt::Key_Escape);  // application-wide shortcut
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::fault; }, 3000))
      << state_name(status().state);
  EXPECT_EQ(status().fault, FaultCode::estop);
  EXPECT_FALSE(status().drives_enabled);
  pump(300);
  EXPECT_LT(measured().x(), kPaperMoveEnd.x() - 0.05) << "stopped well before the target";
  EXPECT_TRUE(wait_until(
      [&] { return widget<StateBar>(*window_, "stateBar")->reset_button()->isEnabled(); }, 2000));
  EXPECT_FALSE(planner->go_button()->isEnabled());
}

TEST_F(Console, ARefusedTargetShowsItsReasonAndSendsNothing) {
  enable();
  const auto accepted0 = status().commands_accepted;
  const Pose held = setpoint();
  MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
  planner->set_target(Pose(1.15, -0.03, 0.0));
  EXPECT_FALSE(planner->plan().has_value());
  ASSERT_TRUE(wait_until([&] { return !planner->checking(); }, 5000));
  EXPECT_TRUE(planner->verdict().contains("Refused"));
  EXPECT_TRUE(planner->verdict().contains("flat")) << planner->verdict().toStdString();
  EXPECT_FALSE(planner->go_button()->isEnabled());
  planner->go_button()->click();
  planner->set_target(kPaperMoveEnd);
  planner->set_duration(0.05);  // far too fast for the drives
  EXPECT_FALSE(planner->plan().has_value());
  EXPECT_FALSE(planner->go_button()->isEnabled()) << "no Go while it is checked";
  ASSERT_TRUE(wait_until([&] { return !planner->checking(); }, 5000));
  EXPECT_FALSE(planner->plan().has_value());
  EXPECT_TRUE(planner->verdict().contains("speed") || planner->verdict().contains("force"))
      << planner->verdict().toStdString();
  pump(200);
  EXPECT_EQ(status().commands_accepted, accepted0);
  EXPECT_EQ(status().state, CoreState::enabled);
  EXPECT_LT((setpoint() - held).norm(), 1e-12) << "nothing moved";
}

TEST_F(Console, AMalformedProgramShowsItsLineAndColumn) {
  ProgramPanel* program = widget<ProgramPanel>(*window_, "programPanel");
  EXPECT_FALSE(program->load_text("G21 G90\nG0 X1000 Y-500\nG1 X1100 Q3 F100\nM2\n", "bad.ngc"));
  EXPECT_TRUE(program->error_text().startsWith("line 3")) << program->error_text().toStdString();
  EXPECT_EQ(program->view()->error_line(), 3);
  EXPECT_FALSE(program->start_button()->isEnabled());
  EXPECT_TRUE(program->load_text("G21 G90\nG0 X1000 Y-500\nM2\n", "good.ngc"));
  EXPECT_EQ(program->view()->error_line(), 0);
}

TEST_F(Console, AProgramRunsWithItsRunningLineHighlighted) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* program = widget<ProgramPanel>(*window_, "programPanel");
  ASSERT_TRUE(program->load_file(ARCHI_SOURCE_DIR "/resources/programs/contour-pocket.ngc"))
      << program->error_text().toStdString();
  ASSERT_TRUE(wait_until([&] { return program->start_button()->isEnabled(); }, 5000));
  program->start_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::running; }, 2000))
      << "program state " << program_state_name(status().program);
  std::set<int> highlighted, reported;
  ASSERT_TRUE(wait_until(
      [&] {
        if (program->view()->running_line() > 0)
          highlighted.insert(program->view()->running_line());
        if (status().program_line > 0) reported.insert(status().program_line);
        return status().program != ProgramState::running;
      },
      60000));
  EXPECT_EQ(status().state, CoreState::enabled) << status().fault_message();
  EXPECT_TRUE(highlighted.count(9)) << "N30 G3, the full circle, is line 9";
  for (int line : highlighted) EXPECT_TRUE(reported.count(line)) << line;
  EXPECT_GE(highlighted.size(), 8u);
  EXPECT_EQ(program->view()->running_line(), 0) << "no highlight once it has ended";
}

TEST_F(Console, AProgramPausesAndResumesAlongItsPath) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* program = widget<ProgramPanel>(*window_, "programPanel");
  ASSERT_TRUE(program->load_file(ARCHI_SOURCE_DIR "/resources/programs/full-turn.ngc"))
      << program->error_text().toStdString();
  ASSERT_TRUE(wait_until([&] { return program->start_button()->isEnabled(); }, 5000));
  program->start_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::running; }, 2000));
  pump(1200);
  ASSERT_TRUE(program->pause_button()->isEnabled());
  EXPECT_FALSE(program->start_button()->isEnabled()) << "no second start while it runs";
  program->pause_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::paused; }, 3000))
      << program_state_name(status().program);
  ASSERT_TRUE(wait_until([&] { return link_->latest()->feed == 0.0; }, 3000))
      << "decelerated to rest";
  const Pose held = setpoint();
  pump(300);
  EXPECT_LT((setpoint() - held).norm(), 1e-9) << "paused: the setpoint holds";
  EXPECT_LT(std::abs(measured().z() - held.z()), radians(0.05)) << "and the machine with it";
  ASSERT_TRUE(wait_until([&] { return program->resume_button()->isEnabled(); }, 1000));
  program->resume_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::running; }, 2000));
  ASSERT_TRUE(wait_until([&] { return status().program != ProgramState::running; }, 30000));
  EXPECT_EQ(status().state, CoreState::enabled) << status().fault_message();
  EXPECT_NEAR(setpoint().z(), 0.0, 1e-6) << "full-turn.ngc ends at C0";
}

TEST_F(Console, SingleBlockPausesTheProgramAtEachBlockEndUntilResumed) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* program = widget<ProgramPanel>(*window_, "programPanel");
  auto* single_block = widget<QCheckBox>(*program, "singleBlock");
  ASSERT_TRUE(program->load_file(ARCHI_SOURCE_DIR "/resources/programs/full-turn.ngc"))
      << program->error_text().toStdString();
  ASSERT_TRUE(wait_until([&] { return program->start_button()->isEnabled(); }, 5000));
  single_block->click();
  ASSERT_TRUE(wait_until([&] { return status().single_block; }, 1000)) << "the core owns it";
  program->start_button()->click();
  std::vector<int> paused_after;  // the line running when each pause came to rest
  for (int pause = 0; pause < 2; ++pause) {
    ASSERT_TRUE(wait_until(
        [&] { return status().program == ProgramState::paused && link_->latest()->feed == 0.0; },
        10000))
        << "pause " << pause << ": " << program_state_name(status().program);
    paused_after.push_back(status().program_line);
    const Pose held = setpoint();
    pump(200);
    EXPECT_LT((setpoint() - held).norm(), 1e-9) << "at rest where the block ends";
    ASSERT_TRUE(wait_until([&] { return program->resume_button()->isEnabled(); }, 1000));
    program->resume_button()->click();
    ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::running; }, 2000));
  }
  EXPECT_EQ(paused_after, (std::vector<int>{6, 7})) << "after the G0 and after the first turn";
  // Off again: the rest runs through.
  single_block->click();
  ASSERT_TRUE(wait_until([&] { return !status().single_block; }, 1000));
  ASSERT_TRUE(wait_until([&] { return status().program != ProgramState::running; }, 30000))
      << program_state_name(status().program);
  EXPECT_EQ(status().state, CoreState::enabled) << status().fault_message();
  EXPECT_NEAR(setpoint().z(), 0.0, 1e-6) << "full-turn.ngc ends at C0";
}

TEST_F(Console, TheSpindleAndTheFeedAchievedFollowTheProgramAndTheSlider) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* program = widget<ProgramPanel>(*window_, "programPanel");
  auto* feed = widget<QSlider>(*program, "feedOverride");
  // 60 mm at 1200 mm/min with the spindle on, 60 mm with it off: 3 s each at 100 %.
  ASSERT_TRUE(
      program->load_text("G17 G21 G90\nG0 X1150 Y-550 C0\nM3 S1200\nG1 X1210 F1200\n"
                         "M5\nG1 X1150\nM30\n",
                         "spindle.ngc"))
      << program->error_text().toStdString();
  ASSERT_TRUE(wait_until([&] { return program->start_button()->isEnabled(); }, 5000))
      << program->status_text().toStdString();
  EXPECT_TRUE(program->motion_text().endsWith("spindle off"))
      << program->motion_text().toStdString();
  program->start_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().spindle_on; }, 5000)) << "the core turns it on";
  EXPECT_TRUE(
      wait_until([&] { return program->motion_text().endsWith("spindle on, 1200 rpm"); }, 1000))
      << program->motion_text().toStdString();
  // The slider is the core's feed override; beside it, the feed the core then achieves.
  feed->setValue(50);
  ASSERT_TRUE(wait_until([&] { return status().feed_override == 0.5; }, 1000));
  EXPECT_TRUE(wait_until(
      [&] { return program->motion_text().startsWith("achieved 50 % · 600 mm/min"); }, 3000))
      << program->motion_text().toStdString();
  EXPECT_EQ(status().program, ProgramState::running) << "still on the spindle's line";
  // M5: off on the next line, while the program goes on.
  ASSERT_TRUE(wait_until([&] { return !status().spindle_on; }, 10000));
  EXPECT_TRUE(wait_until([&] { return program->motion_text().endsWith("spindle off"); }, 1000))
      << program->motion_text().toStdString();
  EXPECT_EQ(status().program, ProgramState::running);
  feed->setValue(100);
  ASSERT_TRUE(wait_until([&] { return status().program != ProgramState::running; }, 10000));
  EXPECT_EQ(status().state, CoreState::enabled) << status().fault_message();
}

TEST_F(Console, TheStrategyTabAppliesAStrategyAndItsPreloadThroughTheCore) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::strategy);
  StrategyPanel* panel = widget<StrategyPanel>(*window_, "strategyPanel");
  panel->choose(Strategy::two_arm, 25.0);
  panel->apply_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().strategy == Strategy::two_arm; }, 1000));
  EXPECT_DOUBLE_EQ(status().preload, 25.0);
  ASSERT_TRUE(wait_until([&] { return link_->latest()->strategy == Strategy::two_arm; }, 1000));
  panel->choose(Strategy::min_euclidean, 0.0);
  panel->apply_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().strategy == Strategy::min_euclidean; }, 1000));
  EXPECT_DOUBLE_EQ(status().preload, 0.0) << "the preload belongs to the two-arm strategy";
}

TEST_F(Console, LosingTheCoreGreysOutEveryCommandAtOnce) {
  JogPanel* const jog_panel = widget<JogPanel>(*window_, "jogPanel");
  MovePlanner* const planner = widget<MovePlanner>(*window_, "movePlanner");
  ProgramPanel* const program_panel = widget<ProgramPanel>(*window_, "programPanel");
  StateBar* const bar = widget<StateBar>(*window_, "stateBar");
  enable();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ASSERT_TRUE(program_panel->load_file(ARCHI_SOURCE_DIR "/resources/programs/full-turn.ngc"));
  ASSERT_TRUE(wait_until([&] { return planner->go_button()->isEnabled(); }, 5000));
  QElapsedTimer since_kill;
  core_->kill_hard();
  since_kill.start();
  ASSERT_TRUE(wait_until([&] { return !window_->commands_available(); }, 1000));
  const auto latency = since_kill.elapsed();
  std::printf("[ measure  ] commands greyed out %lld ms after the core was killed\n",
              static_cast<long long>(latency));
  pump(20);
  EXPECT_TRUE(bar->connection_text().contains("NO CORE"));
  EXPECT_TRUE(bar->connection_text().contains("core lost"));
  for (QPushButton* b : {bar->enable_button(), bar->disable_button(), bar->reset_button(),
                         planner->go_button(), program_panel->start_button(),
                         widget<StrategyPanel>(*window_, "strategyPanel")->apply_button(),
                         jog_panel->button(JogAxis::x, 1), jog_panel->button(JogAxis::theta, -1)})
    EXPECT_FALSE(b->isEnabled()) << b->text().toStdString();
  EXPECT_TRUE(bar->estop_button()->isEnabled()) << "e-stop stays reachable";
}

TEST_F(Console, TheComparisonRunsEachStrategyOnTheCore) {
  ComparisonView* const comparison = widget<ComparisonView>(*window_, "comparisonView");
  enable();
  const Strategy before = status().strategy;
  ASSERT_TRUE(window_->run_comparison());
  ComparisonRunner& runner = *widget<ComparisonRunner>(*window_, "comparisonRunner");
  QString message;
  bool ok = false;
  QObject::connect(&runner, &ComparisonRunner::finished,
                   [&](bool o, const QString& m) { ok = o, message = m; });
  ASSERT_TRUE(wait_until([&] { return !runner.running(); }, 60000));
  ASSERT_TRUE(ok) << message.toStdString();
  ASSERT_EQ(runner.runs().size(), 3u);
  double peak[3] = {};
  for (const StrategyRun& run : runner.runs()) {
    EXPECT_GT(run.samples.size(), 800u) << "0.4 s at 2 kHz, and the tail";
    EXPECT_TRUE(std::all_of(run.samples.begin(), run.samples.end(),
                            [&](const TelemetrySample& s) { return s.strategy == run.strategy; }));
    peak[static_cast<int>(run.strategy)] = run.peak_force_N;
  }
  EXPECT_GT(peak[1], 20.0);
  EXPECT_LE(peak[2], peak[1] * 1.02) << "the minimum infinity norm has the lowest peak force";
  EXPECT_TRUE(comparison->table_text().contains("reference"));
  ASSERT_TRUE(wait_until([&] { return status().strategy == before; }, 1000)) << "strategy restored";
  QTemporaryDir dir;
  EXPECT_TRUE(comparison->write_png(dir.filePath("c.png")));
  QString error;
  ASSERT_TRUE(comparison->write_csv(dir.filePath("c.csv"), &error)) << error.toStdString();
  QFile csv(dir.filePath("c.csv"));
  ASSERT_TRUE(csv.open(QIODevice::ReadOnly));
  EXPECT_GT(csv.readAll().count('\n'), 2400);
}

TEST_F(Console, RecordingWritesEveryTickToCsv) {
  QTemporaryDir dir;
  const QString path = dir.filePath("t.csv");
  QString error;
  ASSERT_TRUE(window_->start_recording(path, &error)) << error.toStdString();
  pump(600);
  window_->stop_recording();
  QFile file(path);
  ASSERT_TRUE(file.open(QIODevice::ReadOnly | QIODevice::Text));
  QTextStream in(&file);
  ASSERT_EQ(in.readLine(), TelemetryRecorder::header());
  std::uint64_t rows = 0, previous = 0;
  while (!in.atEnd()) {
    const QString line = in.readLine();
    const std::uint64_t tick = line.section(',', 0, 0).toULongLong();
    if (rows > 0) {
      EXPECT_EQ(tick, previous + 1) << "consecutive ticks";
    }
    previous = tick;
    ++rows;
  }
  EXPECT_EQ(rows, recorded_rows(*window_));
  EXPECT_GT(rows, 600u);
}

}  // namespace
}  // namespace archi::console::testing
