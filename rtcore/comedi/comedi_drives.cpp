#include "comedi_drives.hpp"

#include <cerrno>
#include <cstring>
#include <sstream>

namespace archi {

namespace {

std::string comedi_error_text() {
  const int e = comedi_errno();
  const char* s = comedi_strerror(e);
  return s ? std::string(s) : std::string("error ") + std::to_string(e);
}

const char* type_name(int type) {
  switch (type) {
    case COMEDI_SUBD_UNUSED:
      return "an unused subdevice";
    case COMEDI_SUBD_AI:
      return "an analog input subdevice";
    case COMEDI_SUBD_AO:
      return "an analog output subdevice";
    case COMEDI_SUBD_DI:
      return "a digital input subdevice";
    case COMEDI_SUBD_DO:
      return "a digital output subdevice";
    case COMEDI_SUBD_DIO:
      return "a digital I/O subdevice";
    case COMEDI_SUBD_COUNTER:
      return "a counter subdevice";
    default:
      return "a subdevice of another kind";
  }
}

comedi_insn make_insn(unsigned kind, unsigned subdevice, unsigned channel, lsampl_t* data,
                      unsigned n) {
  comedi_insn i;
  std::memset(&i, 0, sizeof i);
  i.insn = kind;
  i.n = n;
  i.data = data;
  i.subdev = subdevice;
  i.chanspec = CR_PACK(channel, 0, AREF_GROUND);
  return i;
}

std::string key_of(const char* table, const char* field, int drive) {
  std::ostringstream k;
  k << "hardware." << table << "." << field;
  if (drive >= 0) k << "[" << drive + 1 << "]";
  return k.str();
}

}  // namespace

ComediDrives::ComediDrives(const HardwareSettings& hw, std::string name)
    : hw_(hw), name_(std::move(name)) {
  try {
    // --- force outputs: an AO subdevice, four channels, one range the DAC has.
    Device& ao = device(hw.force_device, "hardware.force.device");
    check_subdevice(ao, hw.force_subdevice, "hardware.force.subdevice", {COMEDI_SUBD_AO},
                    "an analog output");
    for (int i = 0; i < 4; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const unsigned sub = static_cast<unsigned>(hw.force_subdevice);
      const unsigned ch = static_cast<unsigned>(hw.force_channel[u]);
      check_channel(ao, hw.force_subdevice, hw.force_channel[u],
                    key_of("force", "channel", i).c_str());
      const int n_ranges = comedi_get_n_ranges(ao.handle, sub, ch);
      if (hw.force_range >= n_ranges) {
        throw HardwareError("hardware.force.range = " + std::to_string(hw.force_range) + ": " +
                            ao.path + " subdevice " + std::to_string(sub) + " channel " +
                            std::to_string(ch) + " has " + std::to_string(n_ranges) + " range(s)");
      }
      const comedi_range* r =
          comedi_get_range(ao.handle, sub, ch, static_cast<unsigned>(hw.force_range));
      const lsampl_t maxdata = comedi_get_maxdata(ao.handle, sub, ch);
      if (!r || maxdata == 0 || !(r->max > r->min)) {
        throw HardwareError("hardware.force.range: " + ao.path +
                            " gives no usable voltage range for channel " + std::to_string(ch));
      }
      ForceScale& f = force_[u];
      f.newtons_per_volt = hw.newtons_per_volt[u];
      f.polarity = hw.force_polarity[u];
      f.offset_volts = hw.force_offset_V[u];
      f.limit_newtons = hw.force_limit_N;
      f.volts_min = r->min;
      f.volts_max = r->max;
      f.maxdata = maxdata;
      if (hw.force_limit_N / hw.newtons_per_volt[u] > std::max(-r->min, r->max) + 1e-9) {
        std::ostringstream m;
        m << key_of("force", "newtons_per_volt", i) << " = " << hw.newtons_per_volt[u]
          << ": the force limit of " << hw.force_limit_N << " N needs "
          << hw.force_limit_N / hw.newtons_per_volt[u] << " V, beyond the DAC range [" << r->min
          << ", " << r->max << "] V of hardware.force.range";
        throw HardwareError(m.str());
      }
    }
    lock(ao, hw.force_subdevice, "hardware.force.subdevice");

    // --- encoders: a counter each, set to quadrature X4 and zeroed.
    Device& enc = device(hw.encoder_device, "hardware.encoder.device");
    for (int i = 0; i < 4; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const std::string sub_key = key_of("encoder", "subdevice", i);
      check_subdevice(enc, hw.encoder_subdevice[u], sub_key.c_str(), {COMEDI_SUBD_COUNTER},
                      "a counter");
      check_channel(enc, hw.encoder_subdevice[u], hw.encoder_channel[u],
                    key_of("encoder", "channel", i).c_str());
      const unsigned sub = static_cast<unsigned>(hw.encoder_subdevice[u]);
      const unsigned ch = static_cast<unsigned>(hw.encoder_channel[u]);
      lsampl_t mode[2] = {
          INSN_CONFIG_SET_COUNTER_MODE,
          NI_GPCT_COUNTING_MODE_QUADRATURE_X4_BITS | NI_GPCT_COUNTING_DIRECTION_HW_UP_DOWN_BITS};
      lsampl_t arm[2] = {INSN_CONFIG_ARM, NI_GPCT_ARM_IMMEDIATE};
      lsampl_t zero[1] = {0};
      comedi_insn set_mode = make_insn(INSN_CONFIG, sub, ch, mode, 2);
      comedi_insn set_arm = make_insn(INSN_CONFIG, sub, ch, arm, 2);
      comedi_insn set_zero = make_insn(INSN_WRITE, sub, ch, zero, 1);
      if (comedi_do_insn(enc.handle, &set_mode) < 0 || comedi_do_insn(enc.handle, &set_zero) < 0 ||
          comedi_do_insn(enc.handle, &set_arm) < 0) {
        throw HardwareError(
            sub_key + ": " + enc.path + " subdevice " + std::to_string(sub) +
            " refuses quadrature X4 counting, zeroing or arming: " + comedi_error_text());
      }
      lock(enc, hw.encoder_subdevice[u], sub_key.c_str());
      EncoderScale& e = encoder_[u];
      e.metres_per_count = hw.metres_per_count[u];
      e.polarity = hw.encoder_polarity[u];
      e.offset_metres = hw.encoder_offset_m[u];
    }

    // --- digital inputs and outputs: one (DIO, DI or DO) subdevice each, channels < 32.
    Device& in = device(hw.input_device, "hardware.inputs.device");
    check_subdevice(in, hw.input_subdevice, "hardware.inputs.subdevice",
                    {COMEDI_SUBD_DI, COMEDI_SUBD_DIO}, "a digital input");
    const bool in_dio =
        comedi_get_subdevice_type(in.handle, static_cast<unsigned>(hw.input_subdevice)) ==
        COMEDI_SUBD_DIO;
    auto input = [&](int channel, const std::string& key) {
      if (channel < 0) return;
      check_channel(in, hw.input_subdevice, channel, key.c_str());
      if (channel >= 32)
        throw HardwareError(key + " = " + std::to_string(channel) +
                            ": inputs must be on channels 0..31");
      if (in_dio && comedi_dio_config(in.handle, static_cast<unsigned>(hw.input_subdevice),
                                      static_cast<unsigned>(channel), COMEDI_INPUT) < 0) {
        throw HardwareError(key + ": cannot make channel " + std::to_string(channel) +
                            " an input: " + comedi_error_text());
      }
    };
    for (int i = 0; i < 4; ++i) {
      const auto u = static_cast<std::size_t>(i);
      input(hw.amplifier_fault[u], key_of("inputs", "amplifier_fault", i));
      input(hw.limit_switch[u], key_of("inputs", "limit_switch", i));
      input(hw.home_switch[u], key_of("inputs", "home_switch", i));
      input(hw.index_pulse[u], key_of("inputs", "index_pulse", i));
      input(hw.encoder_fault[u], key_of("inputs", "encoder_fault", i));
    }
    input(hw.estop_chain, "hardware.inputs.estop_chain");

    Device& out = device(hw.output_device, "hardware.outputs.device");
    check_subdevice(out, hw.output_subdevice, "hardware.outputs.subdevice",
                    {COMEDI_SUBD_DO, COMEDI_SUBD_DIO}, "a digital output");
    const bool out_dio =
        comedi_get_subdevice_type(out.handle, static_cast<unsigned>(hw.output_subdevice)) ==
        COMEDI_SUBD_DIO;
    auto output = [&](int channel, const char* key) {
      if (channel < 0) return;
      check_channel(out, hw.output_subdevice, channel, key);
      if (channel >= 32)
        throw HardwareError(std::string(key) + " = " + std::to_string(channel) +
                            ": outputs must be on channels 0..31");
      if (&out == &in && hw.output_subdevice == hw.input_subdevice) {
        const lsampl_t bit = 1u << channel;
        for (int c : {hw.amplifier_fault[0], hw.amplifier_fault[1], hw.amplifier_fault[2],
                      hw.amplifier_fault[3], hw.limit_switch[0],    hw.limit_switch[1],
                      hw.limit_switch[2],    hw.limit_switch[3],    hw.home_switch[0],
                      hw.home_switch[1],     hw.home_switch[2],     hw.home_switch[3],
                      hw.index_pulse[0],     hw.index_pulse[1],     hw.index_pulse[2],
                      hw.index_pulse[3],     hw.encoder_fault[0],   hw.encoder_fault[1],
                      hw.encoder_fault[2],   hw.encoder_fault[3],   hw.estop_chain}) {
          if (c >= 0 && (1u << c) == bit) {
            throw HardwareError(std::string(key) + " = " + std::to_string(channel) +
                                ": that channel is also an input");
          }
        }
      }
      if (out_dio && comedi_dio_config(out.handle, static_cast<unsigned>(hw.output_subdevice),
                                       static_cast<unsigned>(channel), COMEDI_OUTPUT) < 0) {
        throw HardwareError(std::string(key) + ": cannot make channel " + std::to_string(channel) +
                            " an output: " + comedi_error_text());
      }
      output_mask_ |= 1u << channel;
    };
    output(hw.amplifier_enable, "hardware.outputs.amplifier_enable");
    output(hw.charge_pump, "hardware.outputs.charge_pump");
    output(hw.spindle, "hardware.outputs.spindle");
    lock(in, hw.input_subdevice, "hardware.inputs.subdevice");
    lock(out, hw.output_subdevice, "hardware.outputs.subdevice");

    // --- the instruction lists, one per device and direction; never changed after this.
    for (int i = 0; i < 4; ++i) {
      const auto u = static_cast<std::size_t>(i);
      enc.reads.push_back(make_insn(INSN_READ, static_cast<unsigned>(hw.encoder_subdevice[u]),
                                    static_cast<unsigned>(hw.encoder_channel[u]), &counts_[u], 1));
      ao.writes.push_back(make_insn(INSN_WRITE, static_cast<unsigned>(hw.force_subdevice),
                                    static_cast<unsigned>(hw.force_channel[u]), &codes_[u], 1));
      codes_[u] = dac_code(volts_for_force(0.0, force_[u]), force_[u]);
    }
    in.reads.push_back(
        make_insn(INSN_BITS, static_cast<unsigned>(hw.input_subdevice), 0, inputs_.data(), 2));
    out.writes.push_back(
        make_insn(INSN_BITS, static_cast<unsigned>(hw.output_subdevice), 0, outputs_.data(), 2));
    for (auto& d : devices_) {
      d->read_list = comedi_insnlist{static_cast<unsigned>(d->reads.size()), d->reads.data()};
      d->write_list = comedi_insnlist{static_cast<unsigned>(d->writes.size()), d->writes.data()};
    }
  } catch (...) {
    for (auto& d : devices_) {
      for (unsigned s : d->locked) comedi_unlock(d->handle, s);
      comedi_close(d->handle);
    }
    throw;
  }
}

ComediDrives::~ComediDrives() {
  // Drives off and zero force before letting go of the boards.
  enabled_ = false;
  write(DriveForces::Zero());
  for (auto& d : devices_) {
    for (unsigned s : d->locked) comedi_unlock(d->handle, s);
    comedi_close(d->handle);
  }
}

ComediDrives::Device& ComediDrives::device(const std::string& path, const char* key) {
  for (auto& d : devices_)
    if (d->path == path) return *d;
  auto d = std::make_unique<Device>();
  d->path = path;
  d->handle = comedi_open(path.c_str());
  if (!d->handle) {
    throw HardwareError(
        std::string(key) + " = \"" + path + "\": cannot open the device: " + comedi_error_text() +
        " (is the board's driver loaded and configured, and may this user open it?)");
  }
  d->reads.reserve(8);
  d->writes.reserve(8);
  devices_.push_back(std::move(d));
  return *devices_.back();
}

void ComediDrives::check_subdevice(Device& d, int subdevice, const char* key,
                                   std::initializer_list<int> types, const char* what) {
  const int n = comedi_get_n_subdevices(d.handle);
  if (subdevice >= n) {
    throw HardwareError(std::string(key) + " = " + std::to_string(subdevice) + ": " + d.path +
                        " has " + std::to_string(n) + " subdevice(s)");
  }
  const int type = comedi_get_subdevice_type(d.handle, static_cast<unsigned>(subdevice));
  for (int t : types)
    if (t == type) return;
  throw HardwareError(std::string(key) + " = " + std::to_string(subdevice) + ": on " + d.path +
                      " (" +
                      (comedi_get_board_name(d.handle) ? comedi_get_board_name(d.handle) : "?") +
                      ") it is " + type_name(type) + ", not " + what + " subdevice");
}

void ComediDrives::check_channel(Device& d, int subdevice, int channel, const char* key) {
  const int n = comedi_get_n_channels(d.handle, static_cast<unsigned>(subdevice));
  if (channel >= n) {
    throw HardwareError(std::string(key) + " = " + std::to_string(channel) + ": " + d.path +
                        " subdevice " + std::to_string(subdevice) + " has " + std::to_string(n) +
                        " channel(s) (0.." + std::to_string(n - 1) + ")");
  }
}

void ComediDrives::lock(Device& d, int subdevice, const char* key) {
  const auto s = static_cast<unsigned>(subdevice);
  for (unsigned l : d.locked)
    if (l == s) return;
  if (comedi_lock(d.handle, s) < 0) {
    throw HardwareError(
        std::string(key) + " = " + std::to_string(subdevice) + ": " + d.path +
        " subdevice is in use by another process (comedi_lock: " + comedi_error_text() + ")");
  }
  d.locked.push_back(s);
}

DriveReadout ComediDrives::read() {
  DriveReadout out;
  bool io_ok = true;
  for (auto& d : devices_) {  // RT: fixed lists, no allocation
    if (d->read_list.n_insns == 0) continue;
    inputs_[0] = 0;  // INSN_BITS: write nothing, read all
    if (comedi_do_insnlist(d->handle, &d->read_list) != static_cast<int>(d->read_list.n_insns))
      io_ok = false;
  }
  std::uint32_t faults = 0;
  if (!io_ok) faults |= comedi_fault::read_failed;
  if (write_failed_) faults |= comedi_fault::write_failed;
  const lsampl_t bits = inputs_[1];
  auto active = [&](int channel) {
    const bool level = (bits >> channel) & 1u;
    return hw_.inputs_active_low ? !level : level;
  };
  for (int i = 0; i < 4; ++i) {
    const auto u = static_cast<std::size_t>(i);
    out.position[i] = position_of_count(counts_[u], encoder_[u]);
    const auto bit = static_cast<std::uint8_t>(1u << i);
    // An input of this drive on `channel` (−1: not wired): marked wired, and active; true when
    // active.
    auto input = [&](int channel, std::uint8_t& wired, std::uint8_t& now) {
      if (channel < 0) return false;
      wired |= bit;
      if (!active(channel)) return false;
      now |= bit;
      return true;
    };
    if (input(hw_.amplifier_fault[u], out.amplifier_fault_wired, out.amplifier_fault))
      faults |= comedi_fault::amplifier(i);
    if (input(hw_.limit_switch[u], out.limit_wired, out.limit_active))
      faults |= comedi_fault::limit(i);
    if (input(hw_.encoder_fault[u], out.encoder_fault_wired, out.encoder_lost))
      faults |= comedi_fault::encoder(i);
    input(hw_.home_switch[u], out.home_wired, out.home_active);
    input(hw_.index_pulse[u], out.index_wired, out.index_active);
  }
  // The chain reads 1 when closed, whatever active_low says about the switches.
  out.estop_wired = hw_.estop_chain >= 0;
  if (hw_.estop_chain >= 0 && io_ok && !((bits >> hw_.estop_chain) & 1u)) {
    out.estop = true;
    faults |= comedi_fault::estop_chain;
  }
  out.faults = faults;
  out.ok = faults == 0;
  // Drives that failed on their own (amplifier, encoder), when nothing else is wrong.
  std::uint32_t own = 0;
  for (int i = 0; i < 4; ++i) own |= comedi_fault::amplifier(i) | comedi_fault::encoder(i);
  if ((faults & ~own) == 0) {
    for (int i = 0; i < 4; ++i)
      if (faults & (comedi_fault::amplifier(i) | comedi_fault::encoder(i)))
        out.failed_drives |= static_cast<std::uint8_t>(1u << i);
  }
  return out;
}

void ComediDrives::write(const DriveForces& forces) {
  for (int i = 0; i < 4; ++i) {  // RT
    const auto u = static_cast<std::size_t>(i);
    const double f = enabled_ ? forces[i] : 0.0;
    codes_[u] = dac_code(volts_for_force(f, force_[u]), force_[u]);
  }
  pump_ = !pump_;
  lsampl_t bits = 0;
  if (enabled_ && hw_.amplifier_enable >= 0) bits |= 1u << hw_.amplifier_enable;
  if (pump_ && hw_.charge_pump >= 0) bits |= 1u << hw_.charge_pump;
  if (spindle_ && enabled_ && hw_.spindle >= 0) bits |= 1u << hw_.spindle;
  outputs_[0] = output_mask_;
  outputs_[1] = bits;
  bool ok = true;
  for (auto& d : devices_) {
    if (d->write_list.n_insns == 0) continue;
    if (comedi_do_insnlist(d->handle, &d->write_list) != static_cast<int>(d->write_list.n_insns))
      ok = false;
  }
  write_failed_ = !ok;
}

}  // namespace archi
