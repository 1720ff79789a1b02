#pragma once
// The Move tab: a target pose (mm, mm, °), a duration or peak speeds, a time law, or "as fast
// as the drives allow"; the move is checked live (target against the workspace, then the
// whole path against workspace, drive speeds and forces, exactly as the core will check it)
// and previewed before Go. The path check, or the fastest motion's planning
// (motion/fastest_motion.hpp), runs in the background (a 600 s move takes the check over a
// second): Go waits for it, and a result is shown only if it still matches what is typed. The
// verdicts of the last few inputs are kept: the machine at rest again where it was before (a
// move back and forth) is not checked again.
#include <QFutureWatcher>
#include <QWidget>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/model/pose.hpp"
#include "archi/motion/fastest_motion.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/segment.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QRadioButton;

namespace archi::console {

class ProgramFeedPlot;

struct MovePlan {
  Pose target;
  double duration_s = 0.0;
  Profile profile = Profile::sine_ramp;
  /// The fastest move: its chain of Profile::path segments, run as a program; empty for a
  /// move of `duration_s` under `profile`.
  std::vector<Segment> program;
};

class MovePlanner : public QWidget {
  Q_OBJECT
 public:
  MovePlanner(const MachineConfig& config, QWidget* parent = nullptr);

  /// Where the move would begin: the core's current setpoint (update while at rest).
  void set_start(const Pose& setpoint);
  /// The strategy the core uses, for the force check.
  void set_strategy(Strategy strategy, double preload_N);
  void set_target(const Pose& target);
  void set_duration(double seconds);
  void set_profile(Profile profile);
  /// "Fastest (as fast as the drives allow)": the duration follows from the drives' limits.
  void set_fastest();
  bool fastest() const;

  /// The checked move, or nothing when it is refused or still being checked.
  const std::optional<MovePlan>& plan() const { return plan_; }
  /// The verdict an operator reads: why it is refused, or what it will do.
  QString verdict() const;
  /// The path check of what is typed is still running.
  bool checking() const { return checking_; }
  /// Checks run in the background so far (one per input not checked before).
  std::uint64_t checks_run() const { return checks_run_; }
  QPushButton* go_button() const { return go_; }
  void set_commands_enabled(bool on);

 signals:
  /// The path to preview (C's poses), what bounds the feed at each of its points (a planned
  /// fastest move; empty otherwise), the target and whether it is allowed.
  void previewChanged(const std::vector<archi::Pose>& path,
                      const std::vector<archi::FeedLimit>& limits, const archi::Pose& target,
                      bool allowed);
  void goRequested(const archi::console::MovePlan& plan);
  /// The background check of what is typed has ended (plan() and verdict() tell how).
  void checked();

 private:
  /// What a check's verdict depends on.
  struct Inputs {
    Pose start, goal;
    double duration_s = 0.0;
    Profile profile = Profile::sine_ramp;
    bool fastest = false;
    Strategy strategy = Strategy::min_infinity;
    double preload_N = 0.0;
    bool operator==(const Inputs& o) const;
  };
  struct Check {
    Inputs inputs;
    std::uint64_t generation = 0;
    Segment segment;  ///< the move; for a fastest one, its path (duration and law ignored)
    bool fastest = false;
    Pose goal;
    std::vector<Pose> path;
  };
  /// What the background job found: the plan check's verdict, the fastest motion, or why no
  /// feed can follow the path (FeedPlanError).
  struct Checked {
    PlanVerdict verdict;
    FastestMotion fastest;
    std::string feed_error;
  };
  void revalidate();
  void launch(Check check);
  void on_checked();
  /// Shows `result`, the verdict on `done`, if what is typed is still what was checked.
  void show_checked(const Check& done, const Checked& result);
  /// The verdict kept for `inputs`, or nullptr.
  const Checked* remembered(const Inputs& inputs) const;
  void accept_fastest(const Check& done, const FastestMotion& motion);
  void refuse(const QString& why, const std::vector<Pose>& path, const Pose& goal);
  Pose target() const;

  MachineConfig config_;
  Pose start_ = kPaperMoveStart;
  std::optional<MovePlan> plan_;
  bool commands_enabled_ = false;
  std::uint64_t generation_ = 0;  ///< of what is typed; a check of an older one is stale
  bool checking_ = false;
  Check running_;                ///< the check in the background
  std::optional<Check> queued_;  ///< the newest one asked for while another ran
  static constexpr std::size_t kRemembered = 4;
  std::deque<std::pair<Inputs, Checked>> remembered_;  ///< the newest first
  std::uint64_t checks_run_ = 0;
  QFutureWatcher<Checked> watcher_;
  QDoubleSpinBox* x_ = nullptr;
  QDoubleSpinBox* y_ = nullptr;
  QDoubleSpinBox* theta_ = nullptr;
  QRadioButton* by_duration_ = nullptr;
  QRadioButton* by_speed_ = nullptr;
  QRadioButton* fastest_ = nullptr;
  QDoubleSpinBox* duration_ = nullptr;
  QDoubleSpinBox* speed_ = nullptr;
  QDoubleSpinBox* turn_rate_ = nullptr;
  QComboBox* profile_ = nullptr;
  QLabel* verdict_ = nullptr;
  ProgramFeedPlot* feed_plot_ = nullptr;
  QPushButton* go_ = nullptr;
};

}  // namespace archi::console
