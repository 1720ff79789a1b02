#pragma once
// The drive I/O of a machine wired to DAQ boards driven through Comedi (--plant comedi):
// 4 analog force commands, 4 quadrature counters, amplifier enable, charge pump, amplifier
// faults, limit and home switches, the external e-stop chain ([hardware] in archi.toml).
//
// The same code runs against the real libcomedi (archi-rtcore --plant comedi) and against the
// simulated board (archi-rtcore-comedi-sim, --plant comedi-sim): it only calls comedilib.
// Per tick: one comedi_do_insnlist per device for the reads, one per device for the writes
// (one each when all signals of a direction sit on one board).
#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <comedilib.h>

#include "archi/config/hardware_settings.hpp"
#include "archi/plant/drive_io.hpp"
#include "calibration.hpp"

namespace archi {

/// The board does not match [hardware], or cannot be opened: names the key.
class HardwareError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// DriveReadout::faults bits of this backend.
namespace comedi_fault {
inline constexpr std::uint32_t amplifier(int drive) { return 1u << drive; }    ///< bits 0..3
inline constexpr std::uint32_t limit(int drive) { return 1u << (4 + drive); }  ///< bits 4..7
inline constexpr std::uint32_t estop_chain = 1u << 8;  ///< the chain is open
inline constexpr std::uint32_t read_failed = 1u << 9;  ///< comedi_do_insnlist for the reads failed
inline constexpr std::uint32_t write_failed = 1u << 10;  ///< the last write failed
inline constexpr std::uint32_t encoder(int drive) { return 1u << (11 + drive); }  ///< bits 11..14
}  // namespace comedi_fault

class ComediDrives : public DriveIo {
 public:
  /// Opens every device named in `hw`, checks each subdevice's type, channel count and range
  /// against the board's own description, locks the subdevices, configures DIO directions and
  /// the counters (quadrature X4), and builds the instruction lists. Throws HardwareError
  /// naming the [hardware] key that does not fit. `name` is shown in the status ("Comedi
  /// /dev/comedi0", "simulated Comedi board").
  ComediDrives(const HardwareSettings& hw, std::string name);
  ~ComediDrives() override;
  ComediDrives(const ComediDrives&) = delete;
  ComediDrives& operator=(const ComediDrives&) = delete;

  /// Counters and inputs: one comedi_do_insnlist per input device. Real-time.
  DriveReadout read() override;
  /// Force codes, enable, charge pump (toggled here), spindle: one comedi_do_insnlist per
  /// output device. Real-time.
  void write(const DriveForces& forces) override;
  /// Takes effect with the next write(). Real-time.
  void set_enabled(bool enabled) override { enabled_ = enabled; }
  /// hardware.outputs.spindle, where wired; on only while the amplifiers are. Real-time.
  void set_spindle(bool on) override { spindle_ = on; }
  const char* name() const override { return name_.c_str(); }

  /// Calibration in use (tests).
  const ForceScale& force_scale(int drive) const { return force_[static_cast<std::size_t>(drive)]; }
  const EncoderScale& encoder_scale(int drive) const {
    return encoder_[static_cast<std::size_t>(drive)];
  }

 private:
  struct Device {
    std::string path;
    comedi_t* handle = nullptr;
    std::vector<unsigned> locked;
    std::vector<comedi_insn> reads, writes;  // filled at start-up, never resized after
    comedi_insnlist read_list{0, nullptr};
    comedi_insnlist write_list{0, nullptr};
  };
  Device& device(const std::string& path, const char* key);
  void check_subdevice(Device& d, int subdevice, const char* key, std::initializer_list<int> types,
                       const char* what);
  void check_channel(Device& d, int subdevice, int channel, const char* key);
  void lock(Device& d, int subdevice, const char* key);

  HardwareSettings hw_;
  std::string name_;
  std::vector<std::unique_ptr<Device>> devices_;
  std::array<ForceScale, 4> force_{};
  std::array<EncoderScale, 4> encoder_{};
  // Instruction data, written by the board or for it (stable addresses: members).
  std::array<lsampl_t, 4> counts_{};
  std::array<lsampl_t, 2> inputs_{};  // INSN_BITS: mask, bits
  std::array<lsampl_t, 4> codes_{};
  std::array<lsampl_t, 2> outputs_{};  // INSN_BITS: mask, bits
  lsampl_t output_mask_ = 0;
  bool enabled_ = false;
  bool pump_ = false;
  bool spindle_ = false;
  bool write_failed_ = false;
};

}  // namespace archi
