#include "demo_script.hpp"

#include <QPushButton>

#include "archi/protocol/command.hpp"
#include "machine_link.hpp"
#include "main_window.hpp"
#include "move_planner.hpp"
#include "script.hpp"

namespace archi::console {

/// Steps that bring the machine to the paper's start pose, enabled and at rest.
void prepare_machine(Script& script, MainWindow& w, MachineLink& link) {
  auto state = [&link] { return link.status().state; };
  script
      .then(
          "connect to the core", {}, [&link] { return link.connected() && link.latest(); }, 15.0)
      .then(
          "reset a latched fault",
          [&link] {
            if (link.status().fault != FaultCode::none)
              link.send(Command::make(CommandKind::reset));
          },
          [&link] { return link.status().fault == FaultCode::none; }, 3.0)
      .then(
          "enable",
          [&link] {
            if (link.status().state == CoreState::disabled)
              link.send(Command::make(CommandKind::enable));
          },
          [state] { return state() == CoreState::enabled; }, 3.0)
      .then(
          "check the move to the paper's start",
          [&w] {
            w.show_control_tab(MainWindow::ControlTab::move);
            w.planner()->set_profile(Profile::quintic);
            w.planner()->set_duration(1.0);
            w.planner()->set_target(kPaperMoveStart);
          },
          [&w] { return !w.planner()->checking(); }, 5.0)
      .then(
          "move to the paper's start",
          [&w] {
            if (w.planner()->plan()) w.planner()->go_button()->click();
          },
          [&link, state, &script] {
            return script.step_elapsed() > 0.1 && state() == CoreState::enabled &&
                   (from_wire(link.status().setpoint) - kPaperMoveStart).norm() < 1e-6;
          },
          5.0)
      .wait("settle", 0.3);
}

void paper_move(Script& script, MainWindow& w, MachineLink& link) {
  script
      .then(
          "check the paper's move",
          [&w] {
            w.planner()->set_profile(Profile::sine_ramp);
            w.planner()->set_duration(kPaperMoveDuration);
            w.planner()->set_target(kPaperMoveEnd);
          },
          [&w] { return !w.planner()->checking(); }, 5.0)
      .then(
          "run the paper's move", [&w] { w.planner()->go_button()->click(); },
          [&link, &script] {
            return script.step_elapsed() > 0.1 && link.status().state == CoreState::enabled &&
                   (from_wire(link.status().setpoint) - kPaperMoveEnd).norm() < 1e-6;
          },
          5.0)
      .wait("settle", 0.6);
}

}  // namespace archi::console
