// "As fast as the drives allow" in the console: the Move tab plans the fastest motion, Go runs
// it as a program on a real core (whose telemetry says how long it moved and where it ended);
// the mechanism view colours the path by what bounds the feed; the comparison view gives
// each strategy's cycle time; the Program tab runs a program at the time-optimal feed. On weak
// drives (100 N) the force limit binds, on the shipped 750 N ones mostly the drive speed.
#include <QCheckBox>
#include <QFile>
#include <QPushButton>
#include <QTemporaryDir>
#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>

#include "comparison_runner.hpp"
#include "comparison_view.hpp"
#include "console_widgets.hpp"
#include "core_under_test.hpp"
#include "mechanism_view.hpp"
#include "move_planner.hpp"
#include "program_panel.hpp"
#include "qt_test_app.hpp"

namespace archi::console::testing {
namespace {

constexpr double kWeakLimit_N = 100.0;

/// A machine configuration whose drives push at most 100 N (the rest as compiled).
class WeakConfig {
 public:
  WeakConfig() {
    QFile f(path());
    if (!f.open(QIODevice::WriteOnly | QIODevice::Text))
      ADD_FAILURE() << "cannot write " << path().toStdString();
    f.write(QString("[drives]\nforce_limit_N = %1\n").arg(kWeakLimit_N, 0, 'f', 1).toUtf8());
  }
  QString path() const { return dir_.filePath("weak.toml"); }

 private:
  QTemporaryDir dir_;
};

/// Waits for the planner's background work on what is typed.
bool planned(MovePlanner* planner) {
  return wait_until([&] { return !planner->checking(); }, 20000);
}

class FastestOnWeakDrives : public ConsoleOnCore {
 protected:
  FastestOnWeakDrives() { config_file_ = weak_.path(); }

  /// To the paper's start pose at rest, by an ordinary move.
  void to_paper_start() {
    MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
    planner->set_profile(Profile::quintic);
    planner->set_duration(1.0);
    planner->set_target(kPaperMoveStart);
    ASSERT_TRUE(planned(planner));
    ASSERT_TRUE(planner->plan().has_value()) << planner->verdict().toStdString();
    planner->go_button()->click();
    ASSERT_TRUE(wait_until([&] { return status().state == CoreState::moving; }, 2000));
    ASSERT_TRUE(wait_at_rest(5000)) << state_name(status().state);
    ASSERT_TRUE(wait_until([&] { return (setpoint() - kPaperMoveStart).norm() < 1e-9; }, 1000));
    pump(300);  // the planner takes its start from the telemetry at rest
  }

  WeakConfig weak_;
};

TEST_F(FastestOnWeakDrives, ThePapersMoveRunsInThePlannedTimeAndEndsAtTheTarget) {
  ASSERT_EQ(config_.machine.limits.drive_force, kWeakLimit_N);
  enable();
  window_->show_control_tab(MainWindow::ControlTab::move);
  to_paper_start();
  MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
  planner->set_fastest();
  EXPECT_FALSE(planner->go_button()->isEnabled()) << "no Go while it is planned";
  planner->set_target(kPaperMoveEnd);
  ASSERT_TRUE(planned(planner));
  ASSERT_TRUE(planner->plan().has_value()) << planner->verdict().toStdString();
  const MovePlan plan = *planner->plan();
  std::cout << "[planned] " << plan.duration_s << " s: " << planner->verdict().toStdString()
            << "\n";
  EXPECT_FALSE(plan.program.empty()) << "run as a program of Profile::path segments";
  EXPECT_TRUE(planner->verdict().contains("as fast as the drives allow"));
  EXPECT_TRUE(planner->verdict().contains("bound by the drive force"))
      << planner->verdict().toStdString();

  // Every tick the core publishes, from Go on: how long it moved, how hard it pushed.
  int moving_ticks = 0;
  double peak_N = 0.0;
  int saturated = 0;
  QObject::connect(link_.get(), &MachineLink::telemetryArrived, window_.get(), [&] {
    for (const TelemetrySample& s : link_->last_batch()) {
      if (s.state != CoreState::moving) continue;
      ++moving_ticks;
      for (const double f : s.drive_force) peak_N = std::max(peak_N, std::abs(f));
      saturated += (s.flags & kSaturated) != 0 ? 1 : 0;
    }
  });
  const auto dropped0 = link_->dropped();
  ASSERT_TRUE(planner->go_button()->isEnabled());
  planner->go_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().state == CoreState::moving; }, 2000));
  ASSERT_TRUE(wait_at_rest(5000)) << state_name(status().state) << ": " << status().fault_message();
  pump(500);
  EXPECT_EQ(status().fault, FaultCode::none) << status().fault_message();
  EXPECT_EQ(link_->dropped(), dropped0) << "every tick counted";
  const double moved_s = moving_ticks * config_.control.period;
  std::cout << "[measured] " << moved_s << " s moving, peak " << peak_N << " N, " << saturated
            << " saturated ticks; ended " << 1e6 * (setpoint() - kPaperMoveEnd).norm()
            << " µm (setpoint), " << 1e6 * (measured() - kPaperMoveEnd).head<2>().norm()
            << " µm (measured, x y) from the target\n";
  EXPECT_NEAR(moved_s, plan.duration_s, 0.02 * plan.duration_s);
  EXPECT_LT((setpoint() - kPaperMoveEnd).norm(), 1e-6);
  EXPECT_LT((measured() - kPaperMoveEnd).head<2>().norm(), 1e-6);
  EXPECT_LE(peak_N, kWeakLimit_N);
  EXPECT_GE(peak_N, 0.85 * kWeakLimit_N) << "the fastest move uses the drives";
  EXPECT_EQ(saturated, 0);
}

// The Program tab: paper-move.ngc asks more than these drives give at its F and is refused;
// with "Time-optimal feed" ticked it is planned as fast as they allow and runs to its end on
// the core within the force limit.
TEST_F(FastestOnWeakDrives, TheProgramTabRunsAtTheTimeOptimalFeedAProgramItsFeedCannot) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::move);
  to_paper_start();
  window_->show_control_tab(MainWindow::ControlTab::program);
  ProgramPanel* program = widget<ProgramPanel>(*window_, "programPanel");
  auto* time_optimal = widget<QCheckBox>(*program, "timeOptimalFeed");
  ASSERT_FALSE(time_optimal->isChecked()) << "the configuration's default: programmed";
  ASSERT_TRUE(program->load_file(ARCHI_SOURCE_DIR "/resources/programs/paper-move.ngc"))
      << program->error_text().toStdString();
  ASSERT_TRUE(wait_until([&] { return !program->checking(); }, 20000));
  EXPECT_FALSE(program->start_button()->isEnabled());
  EXPECT_TRUE(program->error_text().contains("drive")) << program->error_text().toStdString();
  time_optimal->click();
  ASSERT_TRUE(wait_until([&] { return program->start_button()->isEnabled(); }, 20000))
      << program->status_text().toStdString() << program->error_text().toStdString();
  EXPECT_TRUE(program->status_text().contains("at the time-optimal feed"))
      << program->status_text().toStdString();
  double peak_N = 0.0;
  int saturated = 0;
  QObject::connect(link_.get(), &MachineLink::telemetryArrived, window_.get(), [&] {
    for (const TelemetrySample& s : link_->last_batch()) {
      for (const double f : s.drive_force) peak_N = std::max(peak_N, std::abs(f));
      saturated += (s.flags & kSaturated) != 0 ? 1 : 0;
    }
  });
  program->start_button()->click();
  ASSERT_TRUE(wait_until([&] { return status().program == ProgramState::running; }, 2000));
  ASSERT_TRUE(wait_until([&] { return status().program != ProgramState::running; }, 20000));
  pump(300);
  std::cout << "[measured] " << program->status_text().toStdString() << "; peak " << peak_N
            << " N, " << saturated << " saturated ticks\n";
  EXPECT_EQ(status().fault, FaultCode::none) << status().fault_message();
  EXPECT_LT((setpoint() - kPaperMoveEnd).norm(), 1e-6);
  EXPECT_LE(peak_N, kWeakLimit_N);
  EXPECT_GE(peak_N, 0.85 * kWeakLimit_N);
  EXPECT_EQ(saturated, 0);
}

TEST_F(FastestOnWeakDrives, ATargetOutOfReachIsRefusedAndNothingIsSent) {
  enable();
  window_->show_control_tab(MainWindow::ControlTab::move);
  const auto accepted0 = status().commands_accepted;
  const Pose held = setpoint();
  MovePlanner* planner = widget<MovePlanner>(*window_, "movePlanner");
  planner->set_fastest();
  planner->set_target(Pose(5.0, -0.5, radians(90.0)));
  ASSERT_TRUE(planned(planner));
  EXPECT_FALSE(planner->plan().has_value());
  EXPECT_TRUE(planner->verdict().contains("Refused")) << planner->verdict().toStdString();
  EXPECT_FALSE(planner->go_button()->isEnabled());
  planner->go_button()->click();
  pump(300);
  EXPECT_EQ(status().commands_accepted, accepted0);
  EXPECT_EQ(status().state, CoreState::enabled);
  EXPECT_LT((setpoint() - held).norm(), 1e-12) << "nothing moved";
}

/// What the mechanism view shows of the paper's fastest move under `config`: the share of
/// its path in each limit's runs, indexed by FeedLimit.
std::array<double, kFeedLimits> shown_limit_shares(const MachineConfig& config) {
  qt_app();
  MovePlanner planner(config);
  MechanismView view(config.machine);
  QObject::connect(&planner, &MovePlanner::previewChanged, &view,
                   [&](const std::vector<Pose>& path, const std::vector<FeedLimit>& limits,
                       const Pose&, bool) { view.show_path(path, limits); });
  planner.set_start(kPaperMoveStart);
  planner.set_fastest();
  planner.set_target(kPaperMoveEnd);
  EXPECT_TRUE(planned(&planner));
  EXPECT_TRUE(planner.plan().has_value()) << planner.verdict().toStdString();
  std::array<double, kFeedLimits> shares{};
  const auto& runs = view.path_limit_runs();
  if (runs.empty()) return shares;
  const double intervals = static_cast<double>(runs.back().last - runs.front().first);
  for (const LimitRun& r : runs)
    shares[static_cast<std::size_t>(r.limit)] += static_cast<double>(r.last - r.first) / intervals;
  std::cout << "[shown] " << config.machine.limits.drive_force << " N: force " << shares[1]
            << ", speed " << shares[2] << ", feed change " << shares[3] << ", none " << shares[0]
            << " of the path: " << planner.verdict().toStdString() << "\n";
  return shares;
}

// On weak drives the feed keeps room for a feed change (pause, override, stop) at every
// point: the force such a change would need binds nearly everywhere, the force of the
// programmed feed itself at a few points, the drive speed nowhere.
TEST(FastestPreview, OnWeakDrivesThePathShowsWhereTheForceLimitBinds) {
  const WeakConfig weak;
  const auto shares = shown_limit_shares(load_machine_config(weak.path().toStdString()));
  const double force = shares[static_cast<std::size_t>(FeedLimit::drive_force)];
  const double under_change = shares[static_cast<std::size_t>(FeedLimit::feed_change)];
  EXPECT_GT(force, 0.0) << "force-bound parts";
  EXPECT_GT(force + under_change, 0.9) << "a force limit binds nearly everywhere";
  EXPECT_LT(shares[static_cast<std::size_t>(FeedLimit::drive_speed)], 0.05);
}

TEST(FastestPreview, OnTheShippedDrivesThePathIsMostlySpeedBound) {
  const auto shares = shown_limit_shares(load_machine_config(CoreUnderTest::kConfig));
  EXPECT_GT(shares[static_cast<std::size_t>(FeedLimit::drive_speed)], 0.5);
}

TEST(FastestCycle, OnWeakDrivesTheInfinityNormRunsThePapersMoveFastest) {
  qt_app();
  const WeakConfig weak;
  const MachineConfig config = load_machine_config(weak.path().toStdString());
  MachineLink link("archi-console-test-no-core");  // never started: the view only plans
  ComparisonRunner runner(link);
  ComparisonView view(runner, {}, config);
  ASSERT_TRUE(wait_until([&] { return view.cycle_times().has_value(); }, 60000));
  const auto& t = *view.cycle_times();
  const double two_arm = t[static_cast<std::size_t>(Strategy::two_arm)];
  const double euclidean = t[static_cast<std::size_t>(Strategy::min_euclidean)];
  const double infinity = t[static_cast<std::size_t>(Strategy::min_infinity)];
  std::cout << "[planned] " << two_arm << " / " << euclidean << " / " << infinity
            << " s (two-arm / Euclidean / infinity)\n"
            << view.table_text().toStdString();
  EXPECT_GT(infinity, 0.0);
  EXPECT_LE(infinity, euclidean);
  EXPECT_LE(euclidean, two_arm);
  EXPECT_LT(infinity, 0.96 * two_arm) << "the same path, the same force limit, a shorter cycle";
  EXPECT_TRUE(view.table_text().contains(QString::number(infinity, 'f', 3)))
      << view.table_text().toStdString();
}

}  // namespace
}  // namespace archi::console::testing
