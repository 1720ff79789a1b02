#include "motion_wait.hpp"

#include <chrono>
#include <iostream>
#include <thread>

#include "archi/model/pose.hpp"
#include "ctl_errors.hpp"
#include "report.hpp"

namespace archi::ctl {

bool in_motion(CoreState s) {
  return s == CoreState::moving || s == CoreState::jogging || s == CoreState::stopping;
}

int wait_for_rest(CoreClient& core, double timeout_s) {
  using namespace std::chrono_literals;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    core.heartbeat();
    if (!core.core_alive()) throw CoreLost("core lost while waiting for the motion to end");
    const StatusSnapshot s = core.status();
    if (s.state == CoreState::fault) {
      std::cerr << "archi-ctl: fault: " << fault_name(s.fault) << ": " << s.fault_message() << "\n";
      return kRefused;
    }
    if (!in_motion(s.state)) {
      std::cout << "at rest in state " << state_name(s.state) << ": " << pose_for_operator(s.pose)
                << "\n";
      return 0;
    }
    if (std::chrono::steady_clock::now() > give_up) {
      std::cerr << "archi-ctl: still " << state_name(s.state) << " after " << timeout_s << " s\n";
      return kRefused;
    }
    std::this_thread::sleep_for(20ms);
  }
}

}  // namespace archi::ctl
