#pragma once
// The simulated Comedi board: the comedilib C functions the Comedi backend calls, implemented
// on top of the plant model (archi::Plant), in a library linked in place of libcomedi
// (archi-rtcore-comedi-sim, --plant comedi-sim). It presents two boards:
//
//   /dev/comedi0  "sim-pci-6229": 0 AI (16 ch), 1 AO (4 ch, 16 bit, ±10 V and ±5 V), 2 DIO (32 ch)
//   /dev/comedi1  "sim-pci-6602": 0..7 counters (3 ch each, 32 bit), 8 DIO (32 ch)
//
// and wires them as [hardware] says: the AO channel of drive i commands amplifier i (volts →
// newtons through the configured force constant, polarity and zero), the counters count the
// simulated carriages (the configured scale and polarity; zero where the plant starts), the
// switches sit at the strokes' ends ([drives] stroke_m) and at [homing] switch_position_m.
// One Plant::advance of one control period per write list on the force device.
//
// The amplifiers are powered only while the enable output is on and the e-stop chain is
// closed. The chain opens on request (fault injection) or when the charge-pump output has not
// changed for kChargePumpTicks writes (the external watchdog relay).
//
// Fault injection: $ARCHI_SIM_BOARD_CONTROL names a small text file the board reads at every
// read list (pread, no allocation), whitespace-separated key=value:
//   amplifier_fault=N     drive N (1..4) reports an amplifier fault and makes no force; 0: none
//   encoder_lost=N        drive N's counter stands still and its hardware.inputs.encoder_fault
//                         (where wired) is active; the amplifier still follows its command
//   limit_switch=N        drive N's limit switch is active; 0: none
//   estop_open=1          the e-stop chain is open
//   encoder_glitch=N:C    drive N's counter reads C counts off the truth (a jump); N=0: none
//   fail_calls=1          every comedi_do_insnlist fails (EIO) while set
//   charge_pump_stuck=1   the charge-pump output no longer follows what is written
// $ARCHI_SIM_BOARD_STATE names a file the board rewrites every 10 writes, when the control
// changes and when the amplifiers' power or the chain changes: "board_tick=N applied_tick=M
// enable=E chain=C q=q1,q2,q3,q4 fpk=f1,f2,f3,f4" (true carriage positions, machine convention; the
// largest amplifier output so far, N), for tests. board_tick counts the force device's write lists:
// core tick k makes write k+2 (the core's constructor makes the first), and reads the control file
// at its start, when board_tick is k+1.
#include "archi/config/machine_config.hpp"
#include "archi/model/pose.hpp"

namespace archi {

inline constexpr int kChargePumpTicks =
    3;  ///< writes without a charge-pump edge before the relay drops

/// Sets up the simulated boards for `config` with the plant at rest at `start`. Call before
/// comedi_open. Throws std::invalid_argument if the plant cannot be there.
void attach_simulated_board(const MachineConfig& config, const Pose& start);

}  // namespace archi
