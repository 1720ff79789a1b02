// The machine configuration loader takes any text: it must either return a configuration
// that passes its own range checks or throw ConfigError, never crash or throw anything else.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "archi/config/machine_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const archi::MachineConfig c = archi::parse_machine_config(text, "fuzz.toml");
    // What was accepted is usable: finite, positive where it must be.
    if (!(c.machine.limits.drive_force > 0.0) || !std::isfinite(c.machine.geometry.half_width) ||
        !(c.control.period > 0.0) ||
        !(c.machine.limits.min_arm_angle < c.machine.limits.max_arm_angle))
      __builtin_trap();
  } catch (const archi::ConfigError&) {
  }
  return 0;
}
