#pragma once
// The scripted steps the unattended console (--demo, --screenshot) and the console
// benchmark share: bring the machine to the paper's start pose, then run the paper's move.
namespace archi::console {

class MachineLink;
class MainWindow;
class Script;

/// Connect, reset a latched fault, enable, and move to the paper's start pose at rest.
void prepare_machine(Script& script, MainWindow& w, MachineLink& link);
/// Check and run the paper's move, then settle.
void paper_move(Script& script, MainWindow& w, MachineLink& link);

}  // namespace archi::console
