#pragma once
// The strategy comparison (paper IV): the same motion run on the core once per strategy,
// each from the same start pose and at rest, with its telemetry recorded. Everything goes
// through the protocol: select the strategy, move to the start, run, record, repeat.
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <array>
#include <optional>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/distribution/force_distribution.hpp"
#include "archi/protocol/telemetry.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi::console {

class MachineLink;

/// One strategy's run and the paper's measures of it.
struct StrategyRun {
  Strategy strategy = Strategy::min_euclidean;
  std::vector<TelemetrySample> samples;  ///< from the motion's first tick to a little after its end
  double motion_start_s = 0.0;           ///< core time of the first moving tick
  double peak_force_N = 0.0;             ///< max over drives and time of |F_i|
  double peak_error_x_mm = 0.0;
  double peak_error_y_mm = 0.0;
  double peak_error_theta_deg = 0.0;
};

/// The measures of a recorded run (samples filled in).
void measure(StrategyRun& run);

/// The paper's peak drive forces (IV, table): two-arm 152 N, Euclidean 141 N, infinity 120 N.
inline constexpr std::array<double, kStrategies> kPaperPeakForce_N{152.0, 141.0, 120.0};

/// The paper's move as fast as `config`'s drives allow under each strategy (fastest_motion, the
/// configured preload for the two-arm one), indexed by Strategy: its duration (s), or 0 where
/// no feed can follow it or no motion along it passes the plan check. Not real-time.
std::array<double, kStrategies> fastest_cycle_times(const MachineConfig& config);

class ComparisonRunner : public QObject {
  Q_OBJECT
 public:
  explicit ComparisonRunner(MachineLink& link, QObject* parent = nullptr);

  /// Runs `motion` (segments, the first starting where the runs start) under each strategy,
  /// `preload_N` for the two-arm one. The machine must be enabled and at rest. False with
  /// `error` set when it cannot begin.
  bool start(std::vector<Segment> motion, double preload_N, QString* error);
  /// Stops after the current step; the machine is left where it is.
  void cancel(const QString& why);
  bool running() const { return phase_ != Phase::idle; }
  const std::vector<StrategyRun>& runs() const { return runs_; }
  /// The motion of the last start (for the view's title and CSV).
  const std::vector<Segment>& motion() const { return motion_; }

 signals:
  void progress(const QString& text);
  void finished(bool ok, const QString& message);

 private:
  /// waiting: for the strategy's reply; sending: for the motion's (samples already kept).
  enum class Phase { idle, waiting, to_start, settle, sending, run, tail };
  void step();
  void begin_strategy();
  void go_to_start();
  void send_motion();
  void fail(const QString& why);
  /// Back to the strategy the operator had chosen before the comparison.
  void restore_strategy();
  bool at_rest() const;

  MachineLink& link_;
  std::vector<Segment> motion_;
  double preload_ = 0.0;
  Strategy operator_strategy_ = Strategy::min_infinity;
  double operator_preload_ = 0.0;
  Phase phase_ = Phase::idle;
  int index_ = 0;  ///< strategy being run
  std::vector<StrategyRun> runs_;
  QElapsedTimer phase_clock_;
  double phase_timeout_s_ = 0.0;
  bool seen_motion_ = false;
  std::uint64_t attempt_ = 0;  ///< tells a reply to a cancelled step from a current one
};

}  // namespace archi::console
