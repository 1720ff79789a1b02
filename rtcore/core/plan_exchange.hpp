#pragma once
// The loop's side of the plan checks (docs/design.md "Plan checks and the motion context"): one
// check outstanding at a time, handed to the planner thread with the context it was asked in,
// its verdict taken back on a later tick, and its command answered once, to the holder that
// sent it. A stop cancels it: answered at once, its late result dropped.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "archi/config/control_settings.hpp"
#include "archi/model/pose.hpp"
#include "command_replies.hpp"
#include "fixed_text.hpp"
#include "planner.hpp"

namespace archi {

/// What a plan check depends on besides the motion: a result starts motion, or changes the
/// strategy of a running one, only if this is still what it was when the check was asked for.
struct MotionContext {
  Strategy strategy = Strategy::min_infinity;
  double preload = 0.0;
  std::array<double, 3> kp{};
  std::array<double, 3> kd{};
  std::uint64_t holder = 0;  ///< the command channel holder's connection token
  bool operator==(const MotionContext&) const = default;
};

/// What differs from `then` to `now` ("the gains changed"), for a refusal. Real-time.
void describe_change(const MotionContext& then, const MotionContext& now, MessageText& t);

class PlanExchange {
 public:
  /// What a check was asked for, besides its request.
  struct Asked {
    MotionContext context;  ///< the context it was asked in; its holder gets the answer
    /// The strategy and preload it is checked under: the context's, but for a strategy change
    /// during a motion, where they are the change asked for.
    Strategy strategy = Strategy::min_infinity;
    double preload = 0.0;
    Pose from = Pose::Zero();  ///< move: the hold pose it was planned from
    int first = 0;             ///< program_commit, select_strategy: the first segment it reads
    std::uint64_t motion = 0;  ///< select_strategy: the motion (Core's count) it is for
  };

  /// Requests go to `planner`, with `control` (the configuration's) but for the strategy and
  /// preload; answers go through `replies`. Both are kept by reference.
  PlanExchange(Planner& planner, CommandReplies& replies, const ControlSettings& control)
      : planner_(planner), replies_(replies), control_(control) {}

  /// Hands `request` to the planner, to be checked under `asked.strategy` and `asked.preload`.
  /// false, and the command refused ("busy"), if the planner takes no request now. Real-time.
  bool submit(PlanRequest request, const Asked& asked);

  /// The pending check's verdict, once the planner has it; nothing before, for another ticket,
  /// or for a check cancelled (already answered). The check is no longer pending after it.
  /// Real-time.
  std::optional<PlanResult> take();

  /// A stop came: the planner is told to stop checking and the command is answered now,
  /// refused with plan_cancelled and `why` (a strategy change says the strategy is unchanged).
  /// The check stays pending until its result comes back: the planner may still read the
  /// segments. true if there was a check to cancel. Real-time.
  bool cancel(std::string_view why);

  /// Answers the pending check's command, to the holder that sent it. Real-time.
  void answer(bool accepted, RejectReason reason, std::string_view text);

  /// A check is outstanding (until its result comes back, even when cancelled).
  [[nodiscard]] bool pending() const { return pending_; }
  /// The outstanding (or last) check's command kind and what it was asked for.
  [[nodiscard]] CommandKind kind() const { return kind_; }
  [[nodiscard]] const Asked& asked() const { return asked_; }

 private:
  Planner& planner_;
  CommandReplies& replies_;
  const ControlSettings& control_;
  bool pending_ = false;
  bool answered_ = false;  ///< cancelled: its command has had its reply
  std::uint64_t ticket_ = 0;
  std::uint32_t sequence_ = 0;
  CommandKind kind_ = CommandKind::move;
  Asked asked_;
};

}  // namespace archi
