#include "archi/config/machine_config.hpp"

#include <toml++/toml.h>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "archi/config/plant_step.hpp"

namespace archi {
namespace {

// Reads typed, range-checked values out of the TOML tree and remembers which keys it knew,
// so that a misspelt key is an error instead of a silently ignored setting.
class Reader {
 public:
  Reader(const toml::table& root, std::string_view source) : root_(root), source_(source) {}

  /// Sets `target` if the file has `key`; says whether it had.
  bool number(const char* key, double& target, double min, double max, const char* unit) {
    const toml::node* node = find(key);
    if (!node) return false;
    const auto value = node->value<double>();
    if (!node->is_number() || !value) fail(key, "must be a number (" + std::string(unit) + ")");
    check_range(key, *value, min, max, unit);
    target = *value;
    return true;
  }

  /// A value the file gives as target × scale (mm for m, the width for the half width). A
  /// missing key leaves the target as it is, not rounded through the file's unit.
  void scaled(const char* key, double& target, double scale, double min, double max,
              const char* unit) {
    double value = 0.0;
    if (number(key, value, min, max, unit)) target = value / scale;
  }

  void angle(const char* key, double& target, double min_deg, double max_deg) {
    double deg = 0.0;
    if (number(key, deg, min_deg, max_deg, "degrees")) target = radians(deg);
  }

  void integer(const char* key, int& target, int min, int max) {
    const toml::node* node = find(key);
    if (!node) return;
    const auto value = node->value<int64_t>();
    if (!node->is_integer() || !value) fail(key, "must be a whole number");
    check_range(key, static_cast<double>(*value), min, max, "");
    target = static_cast<int>(*value);
  }

  template <std::size_t N>
  void integers(const char* key, std::array<int, N>& target, int min, int max) {
    const toml::node* node = find(key);
    if (!node) return;
    const toml::array* arr = node->as_array();
    if (!arr || arr->size() != N)
      fail(key, "must be a list of " + std::to_string(N) + " whole numbers");
    for (std::size_t i = 0; i < N; ++i) {
      const auto value = (*arr)[i].value<int64_t>();
      if (!(*arr)[i].is_integer() || !value)
        fail(key, "element " + std::to_string(i + 1) + " is not a whole number");
      check_range(key, static_cast<double>(*value), min, max, "");
      target[i] = static_cast<int>(*value);
    }
  }

  /// +1 or −1 per drive.
  void polarities(const char* key, std::array<int, 4>& target) {
    integers(key, target, -1, 1);
    for (int p : target)
      if (p == 0) fail(key, "elements must be 1 or -1");
  }

  void text(const char* key, std::string& target) {
    const toml::node* node = find(key);
    if (!node) return;
    const auto value = node->value<std::string>();
    if (!node->is_string() || !value || value->empty()) fail(key, "must be a non-empty string");
    target = *value;
  }

  void boolean(const char* key, bool& target) {
    const toml::node* node = find(key);
    if (!node) return;
    if (!node->is_boolean()) fail(key, "must be true or false");
    target = *node->value<bool>();
  }

  template <std::size_t N>
  void numbers(const char* key, std::array<double, N>& target, double min, double max,
               const char* unit) {
    const toml::node* node = find(key);
    if (!node) return;
    const toml::array* arr = node->as_array();
    if (!arr || arr->size() != N)
      fail(key, "must be a list of " + std::to_string(N) + " numbers (" + unit + ")");
    for (std::size_t i = 0; i < N; ++i) {
      const auto value = (*arr)[i].value<double>();
      if (!(*arr)[i].is_number() || !value)
        fail(key, "element " + std::to_string(i + 1) + " is not a number");
      check_range(key, *value, min, max, unit);
      target[i] = *value;
    }
  }

  void strategy(const char* key, Strategy& target) {
    const toml::node* node = find(key);
    if (!node) return;
    const auto name = node->value<std::string>();
    const auto parsed = name ? parse_strategy(*name) : std::nullopt;
    if (!parsed) fail(key, "must be one of \"two-arm\", \"euclidean\", \"infinity\"");
    target = *parsed;
  }

  void strokes(const char* key, std::array<Stroke, 4>& target) {
    const toml::node* node = find(key);
    if (!node) return;
    const toml::array* arr = node->as_array();
    if (!arr || arr->size() != 4) fail(key, "must be a list of 4 [min, max] pairs (m)");
    for (std::size_t i = 0; i < 4; ++i) {
      const toml::array* pair = (*arr)[i].as_array();
      const auto lo = pair && pair->size() == 2 ? (*pair)[0].value<double>() : std::nullopt;
      const auto hi = pair && pair->size() == 2 ? (*pair)[1].value<double>() : std::nullopt;
      if (!lo || !hi || !std::isfinite(*lo) || !std::isfinite(*hi) || !(*lo < *hi))
        fail(key, "drive " + std::to_string(i + 1) + " must be [min, max] with min < max (m)");
      target[i] = {*lo, *hi};
    }
  }

  // Every key of the file must have been read by now.
  void reject_unknown_keys() const { walk(root_, ""); }

 private:
  const toml::node* find(const char* key) {
    known_.insert(key);
    return root_.at_path(key).node();
  }

  void walk(const toml::table& table, const std::string& prefix) const {
    for (const auto& [k, v] : table) {
      const std::string path =
          prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (const toml::table* sub = v.as_table()) {
        walk(*sub, path);
      } else if (!known_.count(path)) {
        std::ostringstream known;
        for (const auto& name : known_) known << "\n  " << name;
        fail(path.c_str(),
             "is not a setting of this program (misspelt?); the known keys are:" + known.str());
      }
    }
  }

  void check_range(const char* key, double value, double min, double max, const char* unit) const {
    if (!(value >= min && value <= max)) {
      std::ostringstream msg;
      msg << "is " << value << ", outside [" << min << ", " << max << "]" << (*unit ? " " : "")
          << unit;
      fail(key, msg.str());
    }
  }

  [[noreturn]] void fail(const char* key, const std::string& what) const {
    throw ConfigError(std::string(source_) + ": key '" + key + "' " + what);
  }

  const toml::table& root_;
  std::string_view source_;
  std::set<std::string> known_;
};

void read_hardware(Reader& r, HardwareSettings& hw, double drive_force, std::string_view source) {
  constexpr int kMaxSub = 255, kMaxChannel = 255;
  r.text("hardware.force.device", hw.force_device);
  r.integer("hardware.force.subdevice", hw.force_subdevice, 0, kMaxSub);
  r.integers("hardware.force.channel", hw.force_channel, 0, kMaxChannel);
  r.integer("hardware.force.range", hw.force_range, 0, 255);
  r.numbers("hardware.force.newtons_per_volt", hw.newtons_per_volt, 0.01, 1.0e5, "N/V");
  r.polarities("hardware.force.polarity", hw.force_polarity);
  r.numbers("hardware.force.offset_V", hw.force_offset_V, -1.0, 1.0, "V");
  hw.force_limit_N = drive_force;
  r.number("hardware.force.limit_N", hw.force_limit_N, 0.0, drive_force,
           "N (at most drives.force_limit_N)");

  r.text("hardware.encoder.device", hw.encoder_device);
  r.integers("hardware.encoder.subdevice", hw.encoder_subdevice, 0, kMaxSub);
  r.integers("hardware.encoder.channel", hw.encoder_channel, 0, kMaxChannel);
  r.numbers("hardware.encoder.metres_per_count", hw.metres_per_count, 1.0e-9, 1.0e-2, "m");
  r.polarities("hardware.encoder.polarity", hw.encoder_polarity);
  r.numbers("hardware.encoder.offset_m", hw.encoder_offset_m, -5.0, 5.0, "m");

  r.text("hardware.inputs.device", hw.input_device);
  r.integer("hardware.inputs.subdevice", hw.input_subdevice, 0, kMaxSub);
  r.integers("hardware.inputs.amplifier_fault", hw.amplifier_fault, -1, kMaxChannel);
  r.integers("hardware.inputs.limit_switch", hw.limit_switch, -1, kMaxChannel);
  r.integers("hardware.inputs.home_switch", hw.home_switch, -1, kMaxChannel);
  r.integers("hardware.inputs.index_pulse", hw.index_pulse, -1, kMaxChannel);
  r.integers("hardware.inputs.encoder_fault", hw.encoder_fault, -1, kMaxChannel);
  r.integer("hardware.inputs.estop_chain", hw.estop_chain, -1, kMaxChannel);
  r.boolean("hardware.inputs.active_low", hw.inputs_active_low);

  r.text("hardware.outputs.device", hw.output_device);
  r.integer("hardware.outputs.subdevice", hw.output_subdevice, 0, kMaxSub);
  r.integer("hardware.outputs.amplifier_enable", hw.amplifier_enable, 0, kMaxChannel);
  r.integer("hardware.outputs.charge_pump", hw.charge_pump, -1, kMaxChannel);
  r.integer("hardware.outputs.spindle", hw.spindle, -1, kMaxChannel);
  (void)source;
}

MachineConfig read(const toml::table& root, std::string_view source) {
  MachineConfig c;
  Reader r(root, source);
  Geometry& g = c.machine.geometry;
  Limits& lim = c.machine.limits;
  Inertia& in = c.machine.inertia;

  r.numbers("geometry.arm_length_m", g.arm_length, 0.1, 5.0, "m");
  r.scaled("geometry.nacelle_width_m", g.half_width, 2.0, 0.001, 1.0, "m");

  r.number("drives.mass_kg", in.drive_mass, 0.01, 100.0, "kg");
  r.number("drives.force_limit_N", lim.drive_force, 1.0, 1.0e5, "N");
  r.number("drives.speed_limit_mps", lim.drive_speed, 0.01, 20.0, "m/s");
  r.strokes("drives.stroke_m", lim.stroke);
  r.number("drives.body_length_m", lim.drive_body_length, 0.0, 2.0, "m");
  r.number("drives.coulomb_friction_N", in.coulomb_friction, 0.0, 1.0e3, "N");
  r.number("drives.viscous_friction_Nspm", in.viscous_friction, 0.0, 1.0e4, "N·s/m");

  r.number("nacelle.mass_kg", in.nacelle_mass, 0.01, 100.0, "kg");
  r.number("nacelle.inertia_kgm2", in.nacelle_inertia, 1.0e-5, 10.0, "kg·m²");

  r.angle("workspace.min_arm_angle_deg", lim.min_arm_angle, 0.0, 89.0);
  r.angle("workspace.max_arm_angle_deg", lim.max_arm_angle, 1.0, 90.0);
  if (!(lim.min_arm_angle < lim.max_arm_angle))
    throw ConfigError(std::string(source) +
                      ": workspace.min_arm_angle_deg must be below workspace.max_arm_angle_deg");
  WorkspaceMargin& near = c.near;
  r.scaled("workspace.near_stroke_mm", near.stroke, 1e3, 0.0, 500.0, "mm");
  r.angle("workspace.near_arm_angle_deg", near.arm_angle, 0.0, 45.0);
  r.scaled("workspace.near_spacing_mm", near.spacing, 1e3, 0.0, 500.0, "mm");

  ControlSettings& ctl = c.control;
  r.number("control.period_s", ctl.period, 1.0e-4, 1.0e-2, "s");
  r.numbers("control.kp", ctl.kp, 0.0, 1.0e8, "N/m, N/m, N·m/rad");
  r.numbers("control.kd", ctl.kd, 0.0, 1.0e6, "N·s/m, N·s/m, N·m·s/rad");
  r.boolean("control.feedforward", ctl.feedforward);
  r.strategy("control.strategy", ctl.strategy);
  r.number("control.preload_N", ctl.preload, -lim.drive_force, lim.drive_force, "N");
  r.number("control.continuity_slack_N", ctl.continuity_slack, 0.0, 100.0, "N");
  r.number("control.lambda_rate_N_per_tick", ctl.lambda_rate, 0.0, 1000.0, "N per tick");
  r.number("control.strategy_blend_s", ctl.strategy_blend_time, 0.0, 5.0, "s");
  r.number("control.feed_ramp_s", ctl.feed_ramp_time, 0.01, 2.0, "s");
  r.scaled("control.following_error_mm", ctl.following_error, 1e3, 0.01, 1000.0, "mm");
  r.angle("control.following_error_deg", ctl.following_error_theta, 0.001, 180.0);

  PlantSettings& p = c.plant;
  r.number("plant.amplifier_time_constant_s", p.amplifier_time_constant, 0.0, 0.1, "s");
  r.number("plant.encoder_resolution_m", p.encoder_resolution, 0.0, 1.0e-2, "m");
  r.integer("plant.substeps", p.substeps, 1, 1000);
  r.boolean("plant.gravity", p.gravity);
  r.numbers("plant.arm_length_error_m", p.arm_length_error, -0.05, 0.05, "m");
  r.numbers("plant.drive_offset_m", p.drive_offset, -0.05, 0.05, "m");
  r.number("plant.arm_stiffness_N_per_m", p.arm_stiffness, 0.0, 1.0e9, "N/m (0: rigid arms)");
  r.number("plant.arm_damping_Ns_per_m", p.arm_damping, 0.0, 1.0e5, "N·s/m");
  if (p.arm_damping > 0.0 && !(p.arm_stiffness > 0.0))
    throw ConfigError(std::string(source) +
                      ": key 'plant.arm_damping_Ns_per_m' needs plant.arm_stiffness_N_per_m > 0 "
                      "(rigid arms have no damper); set a stiffness or remove the damping");
  r.number("plant.encoder_noise_m", p.encoder_noise, 0.0, 1.0e-3, "m (standard deviation)");
  int seed = static_cast<int>(p.encoder_noise_seed);
  r.integer("plant.encoder_noise_seed", seed, 0, 2147483647);
  p.encoder_noise_seed = static_cast<std::uint64_t>(seed);
  r.number("plant.force_ripple_N", p.force_ripple, 0.0, lim.drive_force,
           "N (at most drives.force_limit_N)");
  r.number("plant.force_ripple_period_m", p.force_ripple_period, 1.0e-4, 1.0, "m");
  const int needed = required_substeps(c.machine, p, ctl.period);
  if (p.substeps < needed)
    throw ConfigError(std::string(source) + ": key 'plant.substeps' is " +
                      std::to_string(p.substeps) + ", but plant.arm_stiffness_N_per_m and " +
                      "plant.arm_damping_Ns_per_m with these masses and control.period_s need " +
                      "at least " + std::to_string(needed) +
                      " substeps per control tick to integrate; raise plant.substeps to " +
                      std::to_string(needed) + " or lower the stiffness or damping");

  read_hardware(r, c.hardware, lim.drive_force, source);
  HomingSettings& h = c.homing;
  r.number("homing.speed_mps", h.speed, 0.001, 0.2, "m/s");
  r.number("homing.travel_m", h.travel, 0.01, 3.0, "m");
  r.numbers("homing.switch_position_m", h.switch_position, -5.0, 5.0, "m");
  std::array<double, 3> safe{h.safe_pose[0], h.safe_pose[1], degrees(h.safe_pose[2])};
  r.numbers("homing.safe_pose", safe, -1.0e4, 1.0e4, "m, m, degrees");
  h.safe_pose = {safe[0], safe[1], radians(safe[2])};
  r.number("homing.move_speed_mps", h.move_speed, 0.001, 0.5, "m/s");
  r.number("homing.jog_speed_mps", h.jog_speed, 0.001, 0.2, "m/s");

  PathSettings& path = c.path;
  std::string mode = path.blend ? "blend" : "exact_stop";
  r.text("motion.path_mode", mode);
  if (mode != "blend" && mode != "exact_stop")
    throw ConfigError(std::string(source) + ": motion.path_mode is \"" + mode +
                      "\"; write \"blend\" (G64) or \"exact_stop\" (G61)");
  path.blend = mode == "blend";
  r.scaled("motion.path_tolerance_mm", path.blend_tolerance, 1e3, 0.0001, 10.0, "mm");
  r.number("motion.path_acceleration_mps2", path.acceleration, 0.01, 100.0, "m/s²");
  r.number("motion.smoothing_time_s", path.smoothing_time, 0.001, 0.5, "s");
  r.number("motion.angular_acceleration_radps2", path.angular_acceleration, 0.01, 1000.0, "rad/s²");
  std::string feed =
      path.feed_planning == FeedPlanning::time_optimal ? "time-optimal" : "programmed";
  r.text("motion.feed_planning", feed);
  if (feed != "programmed" && feed != "time-optimal")
    throw ConfigError(std::string(source) + ": key 'motion.feed_planning' is \"" + feed +
                      "\"; write \"programmed\" (the written duration or feed) or "
                      "\"time-optimal\" (as fast as the drives allow)");
  path.feed_planning =
      feed == "time-optimal" ? FeedPlanning::time_optimal : FeedPlanning::programmed;

  SafetySettings& safety = c.safety;
  r.boolean("safety.degraded_stop", safety.degraded_stop);
  r.number("safety.degraded_min_conditioning", safety.degraded_min_conditioning, 0.01, 1.0,
           "(|k| of the failed drive)");

  r.reject_unknown_keys();
  return c;
}

}  // namespace

MachineConfig parse_machine_config(std::string_view text, std::string_view source) {
  try {
    const toml::table root = toml::parse(text, source);
    return read(root, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << source << ":" << e.source().begin.line << ":" << e.source().begin.column
        << ": not valid TOML: " << e.description();
    throw ConfigError(msg.str());
  }
}

MachineConfig load_machine_config(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in)
    throw ConfigError(file.string() + ": cannot be read (does it exist? pass --config FILE)");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_machine_config(text.str(), file.string());
}

}  // namespace archi
