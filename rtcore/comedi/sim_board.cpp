// The simulated Comedi board (sim_board.hpp): comedilib's C functions on top of the Plant.
// Linked in place of libcomedi; only the functions the Comedi backend calls exist.
#include "sim_board.hpp"

#include <comedilib.h>
#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "archi/plant/plant.hpp"
#include "calibration.hpp"

struct comedi_t_struct {
  int board = -1;
};

namespace archi {
namespace {

struct Subdevice {
  int type = COMEDI_SUBD_UNUSED;
  int channels = 0;
  lsampl_t maxdata = 0;
  int ranges = 0;
  bool locked = false;
};

struct Board {
  const char* path;
  const char* name;
  std::array<Subdevice, 9> subdevices{};
  int count = 0;
  comedi_t handle;
  bool open = false;
  std::array<lsampl_t, 4> ao{};  // codes written to AO channels 0..3
  lsampl_t dio = 0;              // output levels written
};

/// What the control file asks for.
struct Injection {
  int amplifier_fault = 0;
  int encoder_lost = 0;
  int limit_switch = 0;
  bool estop_open = false;
  int glitch_drive = 0;
  long glitch_counts = 0;
  bool fail_calls = false;
  bool charge_pump_stuck = false;
  bool operator==(const Injection&) const = default;
};

struct World {
  bool attached = false;
  MachineConfig config;
  std::optional<Plant> plant;
  std::array<Board, 2> boards{Board{"/dev/comedi0", "sim-pci-6229", {}, 3, {0}},
                              Board{"/dev/comedi1", "sim-pci-6602", {}, 9, {1}}};
  comedi_range volts10{-10.0, 10.0, UNIT_volt};
  comedi_range volts5{-5.0, 5.0, UNIT_volt};
  std::array<int, 4> force_board{}, encoder_board{};
  int input_board = -1, output_board = -1;
  std::array<EncoderScale, 4> encoder{};
  std::array<ForceScale, 4> force{};
  int err = 0;
  // Watchdog relay on the charge pump.
  bool pump_seen = false;
  bool pump_level = false;
  int pump_unchanged = 0;
  // Injection.
  int control_fd = -1, state_fd = -1;
  Injection injection;
  std::uint64_t board_tick = 0, applied_tick = 0, control_read_at = ~0ull;
  std::array<double, 4> force_peak{};       // |amplifier output| since the start (N)
  int frozen_drive = 0;                     // encoder_lost: whose counter stands still, 1..4
  lsampl_t frozen_count = 0;                // and at which count
  int state_enable = -1, state_chain = -1;  // as last written to the state file
};

World& world() {
  static World w;
  return w;
}

int board_of(const std::string& path) {
  for (int b = 0; b < 2; ++b)
    if (path == world().boards[static_cast<std::size_t>(b)].path) return b;
  return -1;
}

bool chain_closed() {
  const World& w = world();
  return !w.injection.estop_open && w.pump_unchanged < kChargePumpTicks;
}

/// The spindle output line (hardware.outputs.spindle) is high.
bool spindle_on() {
  const World& w = world();
  const HardwareSettings& hw = w.config.hardware;
  if (w.output_board < 0 || hw.spindle < 0) return false;
  return ((w.boards[static_cast<std::size_t>(w.output_board)].dio >> hw.spindle) & 1u) != 0;
}

bool amplifiers_on() {
  const World& w = world();
  const HardwareSettings& hw = w.config.hardware;
  if (w.output_board < 0 || hw.amplifier_enable < 0) return false;
  return ((w.boards[static_cast<std::size_t>(w.output_board)].dio >> hw.amplifier_enable) & 1u) &&
         chain_closed();
}

double encoder_position(int i) {  // machine convention, not quantised
  const World& w = world();
  return w.plant->drive_positions()[i] - w.config.plant.drive_offset[static_cast<std::size_t>(i)];
}

// --- control and state files (no allocation; pread/pwrite on small files) ---------------------

void read_control() {
  World& w = world();
  if (w.control_fd < 0 || w.control_read_at == w.board_tick) return;
  w.control_read_at = w.board_tick;
  char buf[512];
  const ssize_t n = pread(w.control_fd, buf, sizeof buf - 1, 0);
  if (n < 0) return;
  buf[n] = '\0';
  Injection in;
  for (char* p = buf; *p;) {
    while (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r') ++p;
    if (!*p) break;
    char* eq = std::strchr(p, '=');
    if (!eq) break;
    const std::size_t len = static_cast<std::size_t>(eq - p);
    char* end = nullptr;
    const long v = std::strtol(eq + 1, &end, 10);
    auto is = [&](const char* key) {
      return std::strlen(key) == len && std::strncmp(p, key, len) == 0;
    };
    if (is("amplifier_fault"))
      in.amplifier_fault = static_cast<int>(v);
    else if (is("encoder_lost"))
      in.encoder_lost = static_cast<int>(v);
    else if (is("limit_switch"))
      in.limit_switch = static_cast<int>(v);
    else if (is("estop_open"))
      in.estop_open = v != 0;
    else if (is("fail_calls"))
      in.fail_calls = v != 0;
    else if (is("charge_pump_stuck"))
      in.charge_pump_stuck = v != 0;
    else if (is("encoder_glitch")) {
      in.glitch_drive = static_cast<int>(v);
      if (end && *end == ':') in.glitch_counts = std::strtol(end + 1, &end, 10);
    }
    p = end ? end : eq + 1;
    while (*p && *p != ' ' && *p != '\n' && *p != '\t') ++p;
  }
  if (!(in == w.injection)) {
    w.injection = in;
    w.applied_tick = w.board_tick;
  }
}

void write_state() {
  World& w = world();
  if (w.state_fd < 0) return;
  char buf[320];
  const DrivePositions q = w.plant->drive_positions();
  const auto& f = w.force_peak;
  int n = std::snprintf(buf, sizeof buf,
                        "board_tick=%llu applied_tick=%llu enable=%d chain=%d "
                        "q=%.7f,%.7f,%.7f,%.7f fpk=%.3f,%.3f,%.3f,%.3f spindle=%d",
                        static_cast<unsigned long long>(w.board_tick),
                        static_cast<unsigned long long>(w.applied_tick), amplifiers_on() ? 1 : 0,
                        chain_closed() ? 1 : 0, q[0], q[1], q[2], q[3], f[0], f[1], f[2], f[3],
                        spindle_on() ? 1 : 0);
  if (n < 0 || n > 300) return;
  while (n < 300) buf[n++] = ' ';  // fixed length: no truncation needed
  buf[n++] = '\n';
  (void)!pwrite(w.state_fd, buf, static_cast<std::size_t>(n), 0);
}

// --- instructions -----------------------------------------------------------------------------

lsampl_t input_bits(int board) {
  const World& w = world();
  const HardwareSettings& hw = w.config.hardware;
  lsampl_t bits = 0;
  if (board != w.input_board) return bits;
  const DrivePositions q = w.plant->drive_positions();
  auto set = [&](int channel, bool active) {
    if (channel < 0) return;
    const bool level = hw.inputs_active_low ? !active : active;
    if (level) bits |= 1u << channel;
  };
  for (int i = 0; i < 4; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const Stroke& s = w.config.machine.limits.stroke[u];
    set(hw.amplifier_fault[u], w.injection.amplifier_fault == i + 1);
    set(hw.limit_switch[u], w.injection.limit_switch == i + 1 || q[i] < s.min || q[i] > s.max);
    set(hw.encoder_fault[u], w.injection.encoder_lost == i + 1);
    // The reference (homing.switch_position_m) is the switch's edge, or where an index is
    // wired the first index mark after it: then the switch's edge lies 0.5 mm before, and
    // the marks come every millimetre.
    const double from_home = q[i] - w.config.homing.switch_position[u];
    const bool index_wired = hw.index_pulse[u] >= 0;
    set(hw.home_switch[u], from_home < (index_wired ? 5.0e-4 : 0.0));
    const double pitch = 0.001;
    // A mark spans the 50 µm below each millimetre, so that moving −x it starts at the mark.
    set(hw.index_pulse[u], from_home - pitch * std::floor(from_home / pitch) >= pitch - 5.0e-5);
  }
  if (hw.estop_chain >= 0 && chain_closed()) bits |= 1u << hw.estop_chain;
  return bits;
}

int do_one(int board, comedi_insn& insn) {
  World& w = world();
  Board& b = w.boards[static_cast<std::size_t>(board)];
  if (insn.subdev >= static_cast<unsigned>(b.count)) {
    w.err = EINVAL;
    return -1;
  }
  const Subdevice& sd = b.subdevices[insn.subdev];
  const unsigned channel = CR_CHAN(insn.chanspec);
  switch (insn.insn) {
    case INSN_READ:
      if (sd.type == COMEDI_SUBD_COUNTER && insn.n >= 1) {
        lsampl_t value = 0;
        for (int i = 0; i < 4; ++i) {
          const auto u = static_cast<std::size_t>(i);
          if (w.encoder_board[u] == board &&
              static_cast<unsigned>(w.config.hardware.encoder_subdevice[u]) == insn.subdev &&
              static_cast<unsigned>(w.config.hardware.encoder_channel[u]) == channel) {
            value = count_of_position(encoder_position(i), w.encoder[u]);
            if (w.injection.glitch_drive == i + 1)
              value += static_cast<lsampl_t>(w.injection.glitch_counts);
            // A lost encoder's counter stands still at the count it had.
            if (w.injection.encoder_lost != i + 1) {
              if (w.frozen_drive == i + 1) w.frozen_drive = 0;
            } else if (w.frozen_drive != i + 1) {
              w.frozen_drive = i + 1;
              w.frozen_count = value;
            } else {
              value = w.frozen_count;
            }
          }
        }
        insn.data[0] = value;
        return 1;
      }
      break;
    case INSN_WRITE:
      if (sd.type == COMEDI_SUBD_AO && channel < 4 && insn.n >= 1) {
        b.ao[channel] = std::min(insn.data[0], sd.maxdata);
        return 1;
      }
      if (sd.type == COMEDI_SUBD_COUNTER) return 1;  // zeroing: counters count from the start pose
      break;
    case INSN_BITS:
      if ((sd.type == COMEDI_SUBD_DIO || sd.type == COMEDI_SUBD_DI || sd.type == COMEDI_SUBD_DO) &&
          insn.n >= 2) {
        const lsampl_t mask = insn.data[0];
        lsampl_t written = (b.dio & ~mask) | (insn.data[1] & mask);
        const HardwareSettings& hw = w.config.hardware;
        if (mask != 0 && board == w.output_board && hw.charge_pump >= 0) {
          bool level = (written >> hw.charge_pump) & 1u;
          if (w.injection.charge_pump_stuck) {  // the output stays where it was
            level = w.pump_level;
            written = (written & ~(1u << hw.charge_pump)) | (level ? 1u << hw.charge_pump : 0u);
          }
          if (w.pump_seen && level == w.pump_level)
            ++w.pump_unchanged;
          else
            w.pump_unchanged = 0;
          w.pump_seen = true;
          w.pump_level = level;
        }
        b.dio = written;
        insn.data[1] = input_bits(board) | (b.dio & ~input_bits(board));
        return 2;
      }
      break;
    case INSN_CONFIG:
      if (sd.type == COMEDI_SUBD_COUNTER && insn.n >= 1 &&
          (insn.data[0] == INSN_CONFIG_SET_COUNTER_MODE || insn.data[0] == INSN_CONFIG_ARM)) {
        return static_cast<int>(insn.n);
      }
      break;
    default:
      break;
  }
  w.err = EINVAL;
  return -1;
}

/// After the force device's write list: the amplifiers follow their codes for one period.
void step_plant() {
  World& w = world();
  const HardwareSettings& hw = w.config.hardware;
  const Board& b = w.boards[static_cast<std::size_t>(w.force_board[0])];
  DriveForces f = DriveForces::Zero();
  for (int i = 0; i < 4; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const Board& fb = w.boards[static_cast<std::size_t>(w.force_board[u])];
    const lsampl_t code = fb.ao[static_cast<std::size_t>(hw.force_channel[u]) % 4];
    f[i] = w.injection.amplifier_fault == i + 1
               ? 0.0
               : force_for_volts(volts_of_code(code, w.force[u]), w.force[u]);
  }
  (void)b;
  w.plant->set_enabled(amplifiers_on());
  w.plant->command(f);
  w.plant->advance(w.config.control.period);
  for (int i = 0; i < 4; ++i)
    w.force_peak[static_cast<std::size_t>(i)] =
        std::max(w.force_peak[static_cast<std::size_t>(i)], std::abs(w.plant->drive_forces()[i]));
  ++w.board_tick;
  const int enable = amplifiers_on() ? 1 : 0, chain = chain_closed() ? 1 : 0;
  if (w.board_tick % 10 == 0 || w.applied_tick + 1 == w.board_tick || enable != w.state_enable ||
      chain != w.state_chain) {
    w.state_enable = enable;
    w.state_chain = chain;
    write_state();
  }
}

comedi_t* open_board(int b) {
  World& w = world();
  Board& board = w.boards[static_cast<std::size_t>(b)];
  board.open = true;
  return &board.handle;
}

int board_index(comedi_t* it) {
  if (!it || it->board < 0 || it->board > 1 ||
      !world().boards[static_cast<std::size_t>(it->board)].open)
    return -1;
  return it->board;
}

Subdevice* subdevice(comedi_t* it, unsigned s) {
  const int b = board_index(it);
  if (b < 0) return nullptr;
  Board& board = world().boards[static_cast<std::size_t>(b)];
  if (s >= static_cast<unsigned>(board.count)) return nullptr;
  return &board.subdevices[s];
}

}  // namespace

void attach_simulated_board(const MachineConfig& config, const Pose& start) {
  World& w = world();
  w.config = config;
  w.plant.emplace(config, start);
  Board& mio = w.boards[0];
  mio.subdevices[0] = {COMEDI_SUBD_AI, 16, 65535, 1, false};
  mio.subdevices[1] = {COMEDI_SUBD_AO, 4, 65535, 2, false};
  mio.subdevices[2] = {COMEDI_SUBD_DIO, 32, 1, 1, false};
  Board& tio = w.boards[1];
  for (int s = 0; s < 8; ++s)
    tio.subdevices[static_cast<std::size_t>(s)] = {COMEDI_SUBD_COUNTER, 3, 0xffffffffu, 1, false};
  tio.subdevices[8] = {COMEDI_SUBD_DIO, 32, 1, 1, false};
  const HardwareSettings& hw = config.hardware;
  for (int i = 0; i < 4; ++i) {
    const auto u = static_cast<std::size_t>(i);
    w.force_board[u] = board_of(hw.force_device);
    w.encoder_board[u] = board_of(hw.encoder_device);
    w.encoder[u] =
        EncoderScale{hw.metres_per_count[u], hw.encoder_polarity[u], encoder_position(i)};
    const comedi_range& r = hw.force_range == 1 ? w.volts5 : w.volts10;
    w.force[u] = ForceScale{hw.newtons_per_volt[u],
                            hw.force_polarity[u],
                            hw.force_offset_V[u],
                            hw.force_limit_N,
                            r.min,
                            r.max,
                            65535};
  }
  w.input_board = board_of(hw.input_device);
  w.output_board = board_of(hw.output_device);
  // Read once while the core starts, before any thread; nothing sets the environment.
  if (const char* path = std::getenv("ARCHI_SIM_BOARD_CONTROL"))  // NOLINT(concurrency-mt-unsafe)
    w.control_fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (const char* path = std::getenv("ARCHI_SIM_BOARD_STATE"))  // NOLINT(concurrency-mt-unsafe)
    w.state_fd = ::open(path, O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  w.attached = true;
  read_control();
  write_state();
}

}  // namespace archi

using archi::world;

extern "C" {

comedi_t* comedi_open(const char* fn) {
  archi::World& w = world();
  const int b = w.attached && fn ? archi::board_of(fn) : -1;
  if (b < 0) {
    w.err = ENOENT;
    return nullptr;
  }
  return archi::open_board(b);
}

int comedi_close(comedi_t* it) {
  const int b = archi::board_index(it);
  if (b < 0) return -1;
  world().boards[static_cast<std::size_t>(b)].open = false;
  return 0;
}

int comedi_errno(void) { return world().err; }

const char* comedi_strerror(int errnum) {
  const char* text = strerrordesc_np(errnum);  // static text, unlike std::strerror's buffer
  return text != nullptr ? text : "unknown error";
}

int comedi_get_n_subdevices(comedi_t* it) {
  const int b = archi::board_index(it);
  return b < 0 ? -1 : world().boards[static_cast<std::size_t>(b)].count;
}

const char* comedi_get_board_name(comedi_t* it) {
  const int b = archi::board_index(it);
  return b < 0 ? nullptr : world().boards[static_cast<std::size_t>(b)].name;
}

int comedi_get_subdevice_type(comedi_t* it, unsigned int subdevice) {
  const archi::Subdevice* s = archi::subdevice(it, subdevice);
  return s ? s->type : -1;
}

int comedi_get_n_channels(comedi_t* it, unsigned int subdevice) {
  const archi::Subdevice* s = archi::subdevice(it, subdevice);
  return s ? s->channels : -1;
}

lsampl_t comedi_get_maxdata(comedi_t* it, unsigned int subdevice, unsigned int chan) {
  const archi::Subdevice* s = archi::subdevice(it, subdevice);
  return s && chan < static_cast<unsigned>(s->channels) ? s->maxdata : 0;
}

int comedi_get_n_ranges(comedi_t* it, unsigned int subdevice, unsigned int chan) {
  const archi::Subdevice* s = archi::subdevice(it, subdevice);
  return s && chan < static_cast<unsigned>(s->channels) ? s->ranges : -1;
}

comedi_range* comedi_get_range(comedi_t* it, unsigned int subdevice, unsigned int chan,
                               unsigned int range) {
  const archi::Subdevice* s = archi::subdevice(it, subdevice);
  if (!s || s->type != COMEDI_SUBD_AO || chan >= static_cast<unsigned>(s->channels) ||
      range >= static_cast<unsigned>(s->ranges)) {
    world().err = EINVAL;
    return nullptr;
  }
  return range == 0 ? &world().volts10 : &world().volts5;
}

int comedi_lock(comedi_t* it, unsigned int subdevice) {
  archi::Subdevice* s = archi::subdevice(it, subdevice);
  if (!s || s->locked) {
    world().err = EBUSY;
    return -1;
  }
  s->locked = true;
  return 0;
}

int comedi_unlock(comedi_t* it, unsigned int subdevice) {
  archi::Subdevice* s = archi::subdevice(it, subdevice);
  if (!s) return -1;
  s->locked = false;
  return 0;
}

int comedi_dio_config(comedi_t* it, unsigned int subd, unsigned int chan, unsigned int) {
  const archi::Subdevice* s = archi::subdevice(it, subd);
  if (!s || s->type != COMEDI_SUBD_DIO || chan >= static_cast<unsigned>(s->channels)) {
    world().err = EINVAL;
    return -1;
  }
  return 1;
}

int comedi_do_insn(comedi_t* it, comedi_insn* insn) {
  const int b = archi::board_index(it);
  if (b < 0 || !insn) return -1;
  return archi::do_one(b, *insn);
}

int comedi_do_insnlist(comedi_t* it, comedi_insnlist* il) {  // RT: no allocation
  archi::World& w = world();
  const int b = archi::board_index(it);
  if (b < 0 || !il) return -1;
  bool writes = false, force_writes = false;
  for (unsigned i = 0; i < il->n_insns; ++i) {
    const unsigned kind = il->insns[i].insn;
    if (kind == INSN_WRITE || (kind == INSN_BITS && il->insns[i].data[0] != 0)) writes = true;
    if (kind == INSN_WRITE && b == w.force_board[0]) force_writes = true;
  }
  if (!writes) archi::read_control();
  if (w.injection.fail_calls) {
    w.err = EIO;
    if (writes && w.pump_seen)
      ++w.pump_unchanged;                   // nothing reached the board: no charge-pump edge
    if (force_writes) archi::step_plant();  // time goes on without the loop
    return -1;
  }
  int done = 0;
  for (unsigned i = 0; i < il->n_insns; ++i) {
    if (archi::do_one(b, il->insns[i]) < 0) break;
    ++done;
  }
  if (force_writes) archi::step_plant();
  return done;
}

}  // extern "C"
