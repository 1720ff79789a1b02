#include "fastest_move.hpp"

#include <iomanip>
#include <iostream>
#include <vector>

#include "archi/motion/fastest_motion.hpp"
#include "archi/protocol/command.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/time_optimal_feed.hpp"
#include "ctl_errors.hpp"
#include "motion_wait.hpp"

namespace archi::ctl {
namespace {

int refused(const char* what, const CommandReply& r) {
  std::cerr << "archi-ctl: move --fastest refused at " << what << " ("
            << reject_reason_name(r.reason) << "): " << r.message() << "\n";
  return kRefused;
}

}  // namespace

int fastest_move(CoreClient& core, const Pose& target, const MachineConfig& config, bool wait) {
  const StatusSnapshot status = core.status();
  ControlSettings control = config.control;  // under what the core runs now
  control.strategy = status.strategy;
  control.preload = status.preload;
  const Segment path = line_segment(from_wire(status.setpoint), target, 1.0);
  FastestMotion planned;
  try {
    planned = fastest_motion(config.machine, control, path, config.path.smoothing_time);
  } catch (const FeedPlanError& e) {
    std::cerr << "archi-ctl: move --fastest: " << e.what() << "\n";
    return kRefused;
  }
  if (!planned.verdict.ok) {
    std::cerr << "archi-ctl: move --fastest: no motion along this path passes the plan check: "
              << planned.verdict.reason << "\n";
    return kRefused;
  }
  const std::vector<Segment>& motion = planned.segments;
  if (motion.size() > kProgramCapacity) {
    std::cerr << "archi-ctl: move --fastest: the move needs " << motion.size()
              << " segments of the core's " << kProgramCapacity
              << "; split it into shorter moves\n";
    return kRefused;
  }
  const double duration = planned.duration();
  const CommandReply loaded = core.send_program(motion);
  if (!loaded.accepted) return refused("its plan check", loaded);
  const CommandReply feed = core.set_feed_override(1.0);
  if (!feed.accepted) return refused("the feed override", feed);
  const CommandReply started = core.start_program();
  if (!started.accepted) return refused("its start", started);
  std::cout << std::fixed << std::setprecision(4) << "move --fastest: " << duration
            << " s planned under the " << strategy_name(control.strategy) << " strategy ("
            << motion.size() << " segments, " << std::setprecision(0)
            << 100.0 * planned.force_headroom << " % of " << config.machine.limits.drive_force
            << " N, " << std::setprecision(2) << config.machine.limits.drive_speed
            << " m/s per drive); its check: peak " << std::setprecision(1)
            << planned.verdict.peak_drive_force << " N at this feed, "
            << planned.verdict.peak_ramp_force << " N if the feed changes (a pause or stop)\n";
  if (!wait) return 0;
  return wait_for_rest(core, duration + 5.0);
}

}  // namespace archi::ctl
