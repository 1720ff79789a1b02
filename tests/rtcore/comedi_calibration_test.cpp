// The Comedi backend's conversions (newtons ↔ volts ↔ DAC codes, counts ↔ metres) and the
// [hardware] / [homing] tables of the configuration.
#include <gtest/gtest.h>

#include <string>

#include "archi/config/machine_config.hpp"
#include "calibration.hpp"

namespace archi {
namespace {

TEST(ComediCalibration, NewtonsToVoltsThroughForceConstantPolarityOffsetAndClamps) {
  ForceScale s;  // 75 N/V, ±10 V, 16 bit
  EXPECT_DOUBLE_EQ(volts_for_force(750.0, s), 10.0);
  EXPECT_DOUBLE_EQ(volts_for_force(-375.0, s), -5.0);
  EXPECT_DOUBLE_EQ(volts_for_force(1000.0, s), 10.0) << "clamped to the force limit first";
  s.polarity = -1;
  EXPECT_DOUBLE_EQ(volts_for_force(150.0, s), -2.0);
  s.offset_volts = 0.1;
  EXPECT_DOUBLE_EQ(volts_for_force(150.0, s), -1.9);
  EXPECT_DOUBLE_EQ(force_for_volts(-1.9, s), 150.0) << "the amplifier undoes the conversion";
  s = ForceScale{};
  s.limit_newtons = 300.0;
  EXPECT_DOUBLE_EQ(volts_for_force(750.0, s), 4.0) << "a low commissioning limit";
  s = ForceScale{};
  s.newtons_per_volt = 50.0;
  s.volts_min = -5.0;
  s.volts_max = 5.0;
  EXPECT_DOUBLE_EQ(volts_for_force(700.0, s), 5.0) << "clamped to the DAC range";
}

TEST(ComediCalibration, DacCodesRoundTripWithinOneStep) {
  const ForceScale s;
  EXPECT_EQ(dac_code(-10.0, s), 0u);
  EXPECT_EQ(dac_code(10.0, s), 65535u);
  EXPECT_EQ(dac_code(0.0, s), 32768u);  // 32767.5 rounds up
  EXPECT_EQ(dac_code(12.0, s), 65535u);
  const double step_newtons = 20.0 / 65535.0 * s.newtons_per_volt;
  for (double f = -750.0; f <= 750.0; f += 37.5) {
    const double back = force_for_volts(volts_of_code(dac_code(volts_for_force(f, s), s), s), s);
    EXPECT_NEAR(back, f, 0.5 * step_newtons + 1e-9) << f;
  }
}

TEST(ComediCalibration, CountsToMetresWithScalePolarityOffsetAndWrap) {
  EncoderScale e{1.0e-6, 1, 0.2};
  EXPECT_DOUBLE_EQ(position_of_count(0, e), 0.2);
  EXPECT_NEAR(position_of_count(1000, e), 0.201, 1e-12);
  EXPECT_NEAR(position_of_count(0xffffffffu, e), 0.2 - 1e-6, 1e-12)
      << "a 32-bit counter below zero";
  e.polarity = -1;
  EXPECT_NEAR(position_of_count(1000, e), 0.199, 1e-12);
  e.metres_per_count = 5.0e-7;
  for (double q : {-0.3, 0.0, 0.2, 0.2000003, 1.7}) {
    EXPECT_NEAR(position_of_count(count_of_position(q, e), e), q, 0.5 * e.metres_per_count + 1e-12)
        << q;
  }
  EXPECT_EQ(count_of_position(0.2 + 1e-6, e), 0xfffffffeu) << "polarity −1, 0.5 µm counts";
}

TEST(ComediConfig, HardwareAndHomingTablesAreReadWithRanges) {
  const MachineConfig c = parse_machine_config(
      "[hardware.force]\ndevice = \"/dev/comedi2\"\nsubdevice = 3\nchannel = [3, 2, 1, "
      "0]\nnewtons_per_volt = [80, 80, 80, 80]\n"
      "polarity = [1, -1, 1, -1]\nlimit_N = 100\n"
      "[hardware.encoder]\ndevice = \"/dev/comedi3\"\nmetres_per_count = [5e-7, 5e-7, 5e-7, 5e-7]\n"
      "[hardware.inputs]\nindex_pulse = [21, 22, 23, 24]\nactive_low = true\n"
      "[hardware.outputs]\nspindle = 5\n"
      "[homing]\nspeed_mps = 0.01\nsafe_pose = [1.0, -0.6, 45.0]\n",
      "test");
  EXPECT_EQ(c.hardware.force_device, "/dev/comedi2");
  EXPECT_EQ(c.hardware.force_subdevice, 3);
  EXPECT_EQ(c.hardware.force_channel[0], 3);
  EXPECT_EQ(c.hardware.force_polarity[1], -1);
  EXPECT_DOUBLE_EQ(c.hardware.force_limit_N, 100.0);
  EXPECT_EQ(c.hardware.encoder_device, "/dev/comedi3");
  EXPECT_DOUBLE_EQ(c.hardware.metres_per_count[2], 5e-7);
  EXPECT_EQ(c.hardware.index_pulse[3], 24);
  EXPECT_TRUE(c.hardware.inputs_active_low);
  EXPECT_EQ(c.hardware.spindle, 5);
  EXPECT_DOUBLE_EQ(c.homing.speed, 0.01);
  EXPECT_NEAR(c.homing.safe_pose[2], radians(45.0), 1e-12);
  // The force limit defaults to the drives' own.
  EXPECT_DOUBLE_EQ(
      parse_machine_config("[drives]\nforce_limit_N = 500\n", "t").hardware.force_limit_N, 500.0);
}

TEST(ComediConfig, ErrorsNameTheFileAndTheKey) {
  auto error_of = [](const std::string& text) {
    try {
      parse_machine_config(text, "machine.toml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("[hardware.force]\npolarity = [1, 0, 1, 1]\n")
                .find("machine.toml: key 'hardware.force.polarity'"),
            std::string::npos);
  EXPECT_NE(error_of("[hardware.force]\nlimit_N = 800\n").find("hardware.force.limit_N"),
            std::string::npos)
      << "above drives.force_limit_N";
  EXPECT_NE(error_of("[hardware.encoder]\nchannel = [0, 0, 0]\n").find("hardware.encoder.channel"),
            std::string::npos);
  EXPECT_NE(error_of("[hardware.inputs]\nestop = 3\n").find("hardware.inputs.estop"),
            std::string::npos)
      << "unknown key";
  EXPECT_NE(error_of("[hardware.outputs]\ndevice = \"\"\n").find("hardware.outputs.device"),
            std::string::npos);
  EXPECT_NE(error_of("[homing]\nspeed_mps = 1.0\n").find("homing.speed_mps"), std::string::npos);
}

}  // namespace
}  // namespace archi
