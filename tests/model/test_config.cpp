// The machine configuration file: resources/archi.toml is the compiled defaults, values
// override them, and every kind of mistake is an error naming the file and the key.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "archi/config/machine_config.hpp"
#include "archi/config/plant_step.hpp"

namespace archi {
namespace {

const std::filesystem::path kDefaultFile =
    std::filesystem::path(ARCHI_SOURCE_DIR) / "resources" / "archi.toml";

// Every field, exactly: the file's decimal values must convert to the very doubles compiled in.
void expect_same(const MachineConfig& a, const MachineConfig& b) {
  const Geometry &ga = a.machine.geometry, &gb = b.machine.geometry;
  EXPECT_EQ(ga.arm_length, gb.arm_length);
  EXPECT_EQ(ga.half_width, gb.half_width);
  EXPECT_EQ(ga.drive_offset, gb.drive_offset);
  const Inertia &ia = a.machine.inertia, &ib = b.machine.inertia;
  EXPECT_EQ(ia.drive_mass, ib.drive_mass);
  EXPECT_EQ(ia.nacelle_mass, ib.nacelle_mass);
  EXPECT_EQ(ia.nacelle_inertia, ib.nacelle_inertia);
  EXPECT_EQ(ia.coulomb_friction, ib.coulomb_friction);
  EXPECT_EQ(ia.viscous_friction, ib.viscous_friction);
  const Limits &la = a.machine.limits, &lb = b.machine.limits;
  EXPECT_EQ(la.drive_force, lb.drive_force);
  EXPECT_EQ(la.drive_speed, lb.drive_speed);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(la.stroke[i].min, lb.stroke[i].min) << "drive " << i + 1;
    EXPECT_EQ(la.stroke[i].max, lb.stroke[i].max) << "drive " << i + 1;
  }
  EXPECT_EQ(la.min_arm_angle, lb.min_arm_angle);
  EXPECT_EQ(la.max_arm_angle, lb.max_arm_angle);
  EXPECT_EQ(la.drive_body_length, lb.drive_body_length);
  EXPECT_EQ(a.near.stroke, b.near.stroke);
  EXPECT_EQ(a.near.arm_angle, b.near.arm_angle);
  EXPECT_EQ(a.near.spacing, b.near.spacing);
  const ControlSettings &ca = a.control, &cb = b.control;
  EXPECT_EQ(ca.period, cb.period);
  EXPECT_EQ(ca.kp, cb.kp);
  EXPECT_EQ(ca.kd, cb.kd);
  EXPECT_EQ(ca.feedforward, cb.feedforward);
  EXPECT_EQ(ca.strategy, cb.strategy);
  EXPECT_EQ(ca.preload, cb.preload);
  EXPECT_EQ(ca.continuity_slack, cb.continuity_slack);
  EXPECT_EQ(ca.lambda_rate, cb.lambda_rate);
  EXPECT_EQ(ca.strategy_blend_time, cb.strategy_blend_time);
  EXPECT_EQ(ca.following_error, cb.following_error);
  EXPECT_EQ(ca.following_error_theta, cb.following_error_theta);
  const PlantSettings &pa = a.plant, &pb = b.plant;
  EXPECT_EQ(pa.amplifier_time_constant, pb.amplifier_time_constant);
  EXPECT_EQ(pa.encoder_resolution, pb.encoder_resolution);
  EXPECT_EQ(pa.substeps, pb.substeps);
  EXPECT_EQ(pa.gravity, pb.gravity);
  EXPECT_EQ(pa.arm_length_error, pb.arm_length_error);
  EXPECT_EQ(pa.drive_offset, pb.drive_offset);
  EXPECT_EQ(a.safety.degraded_stop, b.safety.degraded_stop);
  EXPECT_EQ(a.safety.degraded_min_conditioning, b.safety.degraded_min_conditioning);
  EXPECT_EQ(a.hardware.encoder_fault, b.hardware.encoder_fault);
  EXPECT_EQ(pa.arm_stiffness, pb.arm_stiffness);
  EXPECT_EQ(pa.arm_damping, pb.arm_damping);
  EXPECT_EQ(pa.encoder_noise, pb.encoder_noise);
  EXPECT_EQ(pa.encoder_noise_seed, pb.encoder_noise_seed);
  EXPECT_EQ(pa.force_ripple, pb.force_ripple);
  EXPECT_EQ(pa.force_ripple_period, pb.force_ripple_period);
}

TEST(MachineConfig, TheDefaultFileIsTheCompiledDefaults) {
  expect_same(load_machine_config(kDefaultFile), MachineConfig{});
}

TEST(MachineConfig, AnEmptyFileIsTheCompiledDefaults) {
  expect_same(parse_machine_config("", "empty.toml"), MachineConfig{});
  expect_same(parse_machine_config("[geometry]\n[control]\n", "tables.toml"), MachineConfig{});
}

TEST(MachineConfig, ValuesOverrideTheDefaults) {
  const MachineConfig c = parse_machine_config(R"(
[geometry]
arm_length_m = [0.87, 0.88, 0.89, 0.9]
nacelle_width_m = 0.12
[drives]
mass_kg = 3          # a whole number is a number
stroke_m = [[0.1, 0.8], [1.2, 2.0], [0.0, 0.9], [1.3, 2.1]]
[workspace]
min_arm_angle_deg = 20.0
near_stroke_mm = 35.0
near_arm_angle_deg = 0.0
[control]
strategy = "two-arm"
preload_N = 25.0
lambda_rate_N_per_tick = 0.25
following_error_mm = 2.0
[plant]
substeps = 20
gravity = true
)",
                                               "override.toml");
  MachineConfig expected;
  expected.machine.geometry.arm_length = {0.87, 0.88, 0.89, 0.9};
  expected.machine.geometry.half_width = 0.06;
  expected.machine.inertia.drive_mass = 3.0;
  expected.machine.limits.stroke = {Stroke{0.1, 0.8}, Stroke{1.2, 2.0}, Stroke{0.0, 0.9},
                                    Stroke{1.3, 2.1}};
  expected.control.strategy = Strategy::two_arm;
  expected.control.preload = 25.0;
  expected.control.lambda_rate = 0.25;
  expected.plant.substeps = 20;
  expected.plant.gravity = true;
  // Converted from the units people type: equal up to the last bit or two.
  EXPECT_DOUBLE_EQ(c.machine.limits.min_arm_angle, radians(20.0));
  EXPECT_DOUBLE_EQ(c.control.following_error, 0.002);
  EXPECT_DOUBLE_EQ(c.near.stroke, 0.035);
  expected.near = {c.near.stroke, 0.0, expected.near.spacing};
  expected.machine.limits.min_arm_angle = c.machine.limits.min_arm_angle;
  expected.control.following_error = c.control.following_error;
  expect_same(c, expected);
}

// The message of the ConfigError that parsing `text` throws.
std::string error_of(const std::string& text) {
  try {
    parse_machine_config(text, "machine.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

// The error names the file, the key, and says what is wrong.
void expect_error(const std::string& text, const std::string& key, const std::string& what) {
  const std::string message = error_of(text);
  EXPECT_EQ(message.rfind("machine.toml: ", 0), 0u) << message;
  EXPECT_NE(message.find("'" + key + "'"), std::string::npos) << message;
  EXPECT_NE(message.find(what), std::string::npos) << message;
}

TEST(MachineConfig, RefusesUnknownKeys) {
  expect_error("[geometry]\narm_lenght_m = [0.88, 0.88, 0.88, 0.88]\n", "geometry.arm_lenght_m",
               "misspelt");
  expect_error("[geometri]\narm_length_m = [0.88, 0.88, 0.88, 0.88]\n", "geometri.arm_length_m",
               "misspelt");
  expect_error("force_limit_N = 700.0\n", "force_limit_N", "is not a setting");
}

TEST(MachineConfig, RefusesWrongTypes) {
  expect_error("[drives]\nmass_kg = \"heavy\"\n", "drives.mass_kg", "must be a number (kg)");
  expect_error("[control]\nfeedforward = 1\n", "control.feedforward", "must be true or false");
  expect_error("[plant]\nsubsteps = 2.5\n", "plant.substeps", "must be a whole number");
  expect_error("[geometry]\narm_length_m = 0.88\n", "geometry.arm_length_m",
               "must be a list of 4 numbers");
  expect_error("[geometry]\narm_length_m = [0.88, 0.88, 0.88]\n", "geometry.arm_length_m",
               "must be a list of 4 numbers");
  expect_error("[geometry]\narm_length_m = [0.88, \"long\", 0.88, 0.88]\n", "geometry.arm_length_m",
               "element 2 is not a number");
}

TEST(MachineConfig, RefusesValuesOutOfRange) {
  expect_error("[drives]\nforce_limit_N = -5.0\n", "drives.force_limit_N",
               "is -5, outside [1, 100000] N");
  expect_error("[geometry]\narm_length_m = [0.88, 0.88, 0.88, 50.0]\n", "geometry.arm_length_m",
               "outside");
  expect_error("[control]\npreload_N = 800.0\n", "control.preload_N", "outside");
  expect_error("[plant]\nsubsteps = 0\n", "plant.substeps", "outside");
  expect_error("[control]\nlambda_rate_N_per_tick = -1.0\n", "control.lambda_rate_N_per_tick",
               "is -1, outside [0, 1000] N per tick");
  const std::string crossed = error_of("[workspace]\nmin_arm_angle_deg = 80.0\n");
  EXPECT_EQ(crossed.rfind("machine.toml: ", 0), 0u) << crossed;
  EXPECT_NE(crossed.find("workspace.min_arm_angle_deg must be below workspace.max_arm_angle_deg"),
            std::string::npos)
      << crossed;
}

TEST(MachineConfig, ReadsTheCompliantPlantAndItsExampleFile) {
  const MachineConfig c = parse_machine_config(R"([plant]
arm_stiffness_N_per_m = 5.0e4
arm_damping_Ns_per_m = 30.0
encoder_noise_m = 1.0e-6
encoder_noise_seed = 42
force_ripple_N = 3.0
force_ripple_period_m = 0.024
)",
                                               "compliant.toml");
  MachineConfig expected;
  expected.plant.arm_stiffness = 5.0e4;
  expected.plant.arm_damping = 30.0;
  expected.plant.encoder_noise = 1.0e-6;
  expected.plant.encoder_noise_seed = 42;
  expected.plant.force_ripple = 3.0;
  expected.plant.force_ripple_period = 0.024;
  expect_same(c, expected);
  // The example differs from the defaults in [plant] only.
  MachineConfig example = load_machine_config(kDefaultFile.parent_path() / "compliant-plant.toml");
  EXPECT_GT(example.plant.arm_stiffness, 0.0);
  example.plant = PlantSettings{};
  expect_same(example, MachineConfig{});
}

TEST(MachineConfig, RefusesACompliantPlantItCannotIntegrate) {
  expect_error("[plant]\narm_stiffness_N_per_m = -1.0\n", "plant.arm_stiffness_N_per_m",
               "outside [0, 1e+09] N/m");
  expect_error("[plant]\narm_damping_Ns_per_m = 10.0\n", "plant.arm_damping_Ns_per_m",
               "needs plant.arm_stiffness_N_per_m > 0");
  expect_error("[plant]\nencoder_noise_m = 0.01\n", "plant.encoder_noise_m", "outside");
  expect_error("[plant]\nforce_ripple_N = 800.0\n", "plant.force_ripple_N",
               "at most drives.force_limit_N");
  expect_error("[plant]\nforce_ripple_period_m = 0.0\n", "plant.force_ripple_period_m", "outside");
  expect_error("[plant]\nencoder_noise_seed = -3\n", "plant.encoder_noise_seed", "outside");
  // 10⁸ N/m on these masses: ω ≤ √(k S) ≈ 2·10⁴ rad/s, so a 0.5 ms tick needs
  // 0.5 ms · 2·10⁴ / 0.25 ≈ 41 steps.
  const MachineConfig defaults;
  PlantSettings stiff;
  stiff.arm_stiffness = 1.0e8;
  const int needed = required_substeps(defaults.machine, stiff, defaults.control.period);
  EXPECT_GT(needed, 30);
  EXPECT_LT(needed, 50);
  expect_error("[plant]\narm_stiffness_N_per_m = 1.0e8\n", "plant.substeps",
               "at least " + std::to_string(needed) + " substeps");
  EXPECT_NO_THROW(parse_machine_config(
      "[plant]\narm_stiffness_N_per_m = 1.0e8\nsubsteps = " + std::to_string(needed) + "\n",
      "m.toml"));
}

TEST(MachineConfig, RefusesMalformedTomlWithItsLine) {
  const std::string message = error_of("# machine\n[drives]\nmass_kg = = 3.15\n");
  EXPECT_EQ(message.rfind("machine.toml:3:", 0), 0u) << message;
  EXPECT_NE(message.find("not valid TOML"), std::string::npos) << message;
}

TEST(MachineConfig, RefusesAnUnknownStrategy) {
  expect_error("[control]\nstrategy = \"fastest\"\n", "control.strategy",
               "must be one of \"two-arm\", \"euclidean\", \"infinity\"");
  expect_error("[control]\nstrategy = 2\n", "control.strategy", "must be one of");
}

TEST(MachineConfig, ReadsTheFeedPlanningAndRefusesAnUnknownOne) {
  EXPECT_EQ(MachineConfig{}.path.feed_planning, FeedPlanning::programmed);
  EXPECT_EQ(parse_machine_config("[motion]\nfeed_planning = \"time-optimal\"\n", "m.toml")
                .path.feed_planning,
            FeedPlanning::time_optimal);
  EXPECT_EQ(parse_machine_config("[motion]\nfeed_planning = \"programmed\"\n", "m.toml")
                .path.feed_planning,
            FeedPlanning::programmed);
  expect_error("[motion]\nfeed_planning = \"fastest\"\n", "motion.feed_planning",
               "\"programmed\" (the written duration or feed) or \"time-optimal\"");
}

TEST(MachineConfig, ReadsTheDegradedStopAndChecksItsThreshold) {
  EXPECT_TRUE(MachineConfig{}.safety.degraded_stop) << "on by default";
  const MachineConfig c = parse_machine_config(
      "[safety]\ndegraded_stop = false\ndegraded_min_conditioning = 0.4\n", "m.toml");
  EXPECT_FALSE(c.safety.degraded_stop);
  EXPECT_EQ(c.safety.degraded_min_conditioning, 0.4);
  expect_error("[safety]\ndegraded_stop = \"yes\"\n", "safety.degraded_stop",
               "must be true or false");
  expect_error("[safety]\ndegraded_min_conditioning = 0.0\n", "safety.degraded_min_conditioning",
               "is 0, outside [0.01, 1]");
  expect_error("[hardware.inputs]\nencoder_fault = [25, 26, 27]\n", "hardware.inputs.encoder_fault",
               "must be a list of 4");
}

TEST(MachineConfig, RefusesBadStrokePairs) {
  expect_error("[drives]\nstroke_m = [[0.9, 0.0], [1.2, 2.1], [0.0, 0.9], [1.2, 2.1]]\n",
               "drives.stroke_m", "drive 1 must be [min, max] with min < max");
  expect_error("[drives]\nstroke_m = [[0.0, 0.9], [1.2, 2.1], [0.0], [1.2, 2.1]]\n",
               "drives.stroke_m", "drive 3");
  expect_error("[drives]\nstroke_m = [[0.0, 0.9], [1.2, 2.1], [0.0, 0.9]]\n", "drives.stroke_m",
               "4 [min, max] pairs");
  expect_error("[drives]\nstroke_m = [[0.0, 0.9], [1.2, 2.1], [0.0, 0.9], [1.2, inf]]\n",
               "drives.stroke_m", "drive 4");
}

TEST(MachineConfig, NamesTheFileItCannotRead) {
  const std::filesystem::path missing =
      std::filesystem::path(ARCHI_BINARY_DIR) / "no-such-dir" / "archi.toml";
  try {
    load_machine_config(missing);
    FAIL() << "no error for a missing file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot be read"), std::string::npos) << e.what();
  }
}

TEST(MachineConfig, NamesTheFileOfABadKey) {
  const std::filesystem::path file =
      std::filesystem::path(ARCHI_BINARY_DIR) / "test_config_bad.toml";
  std::ofstream(file) << "[drives]\nspeed_limit_mps = 99.0\n";
  try {
    load_machine_config(file);
    FAIL() << "no error for an out-of-range speed";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file.string() + ": key 'drives.speed_limit_mps'", 0), 0u)
        << e.what();
  }
  std::filesystem::remove(file);
}

TEST(MachineConfig, SearchPrefersTheEnvironmentThenTheSourceTreeOfABuild) {
  namespace fs = std::filesystem;
  const fs::path in_build = fs::path(ARCHI_BINARY_DIR) / "bin" / "archi-rtcore";
  ::unsetenv("ARCHI_CONFIG");
  EXPECT_EQ(find_machine_config(in_build), fs::path(ARCHI_SOURCE_DIR) / "resources" / "archi.toml");
  ::setenv("ARCHI_CONFIG", "/somewhere/else.toml", 1);
  EXPECT_EQ(find_machine_config(in_build), fs::path("/somewhere/else.toml"));
  ::unsetenv("ARCHI_CONFIG");
  // An installed program never reads the source tree it was built from.
  const auto installed = find_machine_config("/nonexistent-prefix/bin/archi-rtcore");
  if (fs::is_regular_file("/etc/archi/archi.toml"))
    EXPECT_EQ(installed, fs::path("/etc/archi/archi.toml"));
  else
    EXPECT_FALSE(installed.has_value());
}

}  // namespace
}  // namespace archi
