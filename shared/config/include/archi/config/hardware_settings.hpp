#pragma once
// [hardware] and [homing] of the machine configuration: how the drives are wired to a DAQ
// board driven through Comedi (--plant comedi, comedi-sim), and how a machine with incremental
// encoders finds its zero. [homing] assumes no board: an EtherCAT CiA 402 backend would use it
// as it is and add its own table next to [hardware].
#include <array>
#include <string>

namespace archi {

/// One signal on a board: which device file, which subdevice, which channel. channel < 0: not
/// wired.
struct ChannelRef {
  std::string device = "/dev/comedi0";
  int subdevice = 0;
  int channel = -1;
  bool wired() const { return channel >= 0; }
};

/// The Comedi wiring and calibration of one machine. Defaults: an NI PCI-6229 (/dev/comedi0:
/// subdevice 1 = 4 AO, 2 = 32 DIO) for outputs and switches, an NI PCI-6602 (/dev/comedi1:
/// subdevices 0..3 = counters) for the encoders.
struct HardwareSettings {
  // Force commands: one AO channel per drive, on one AO subdevice.
  std::string force_device = "/dev/comedi0";
  int force_subdevice = 1;
  std::array<int, 4> force_channel{0, 1, 2, 3};
  int force_range = 0;                                             ///< Comedi range index
  std::array<double, 4> newtons_per_volt{75.0, 75.0, 75.0, 75.0};  ///< amplifier force constant
  std::array<int, 4> force_polarity{1, 1, 1, 1};                   ///< +1 or −1
  std::array<double, 4> force_offset_V{0.0, 0.0, 0.0,
                                       0.0};  ///< added after scaling (amplifier zero)
  double force_limit_N = 750.0;               ///< clamp before the DAC, ≤ drive limit

  // Encoders: one counter per drive (a subdevice each on an NI 660x, channel 0 = the count).
  std::string encoder_device = "/dev/comedi1";
  std::array<int, 4> encoder_subdevice{0, 1, 2, 3};
  std::array<int, 4> encoder_channel{0, 0, 0, 0};
  std::array<double, 4> metres_per_count{1.0e-6, 1.0e-6, 1.0e-6, 1.0e-6};
  std::array<int, 4> encoder_polarity{1, 1, 1, 1};
  /// Drive position (m, machine convention) at count 0: where the drives stand at power-up
  /// when the machine was parked at the park pose. Homing replaces it.
  std::array<double, 4> encoder_offset_m{0.2670835, 1.6329165, 0.1908063, 1.7091937};

  // Digital inputs, all on one DI or DIO subdevice. −1: not wired.
  std::string input_device = "/dev/comedi0";
  int input_subdevice = 2;
  std::array<int, 4> amplifier_fault{8, 9, 10, 11};  ///< active: the amplifier is in fault
  std::array<int, 4> limit_switch{12, 13, 14, 15};   ///< active: beyond a stroke end
  std::array<int, 4> home_switch{16, 17, 18, 19};    ///< active: on the home side
  std::array<int, 4> index_pulse{-1, -1, -1, -1};    ///< the encoder's index (marker), if wired
  /// active: the encoder's signal is lost (a line receiver's fault output), if wired
  std::array<int, 4> encoder_fault{-1, -1, -1, -1};
  int estop_chain = 20;            ///< 1 = chain closed; 0 = e-stop
  bool inputs_active_low = false;  ///< fault, limit, home, index active at 0

  // Digital outputs, all on one DO or DIO subdevice.
  std::string output_device = "/dev/comedi0";
  int output_subdevice = 2;
  int amplifier_enable = 0;  ///< 1 = amplifiers enabled
  int charge_pump =
      1;  ///< toggled every tick: an external watchdog relay drops the amplifiers if it stops
  int spindle = -1;  ///< spindle on: a program's M3 (Core::update_spindle); −1 not wired
};

/// How a machine with incremental encoders finds its zero. Nothing here assumes a board.
struct HomingSettings {
  double speed = 0.02;  ///< m/s of every drive during the search (all four together, −x)
  /// The most the search may travel before it gives up (m): the switches must lie closer.
  double travel = 0.3;
  /// Drive positions (m, machine convention) at the homing references, drives 1..4, met
  /// while the drives move in −x: the home switch's edge, or the first index pulse after it
  /// where one is wired.
  std::array<double, 4> switch_position{0.2, 1.55, 0.12, 1.62};
  /// m, m, rad: where homing ends, and the park pose assumed at power-up (before homing).
  std::array<double, 3> safe_pose{0.95, -0.5, 1.5707963267948966};
  double move_speed = 0.05;  ///< m/s of the nacelle on the way to the safe pose
  double jog_speed = 0.02;   ///< m/s: the fastest drive-space jog accepted before homing
};

}  // namespace archi
