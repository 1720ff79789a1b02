#pragma once
// The machine configuration file (TOML): everything that describes one installed machine.
// resources/archi.toml is the annotated default; every key is optional.
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "archi/config/control_settings.hpp"
#include "archi/config/hardware_settings.hpp"
#include "archi/config/path_settings.hpp"
#include "archi/config/plant_settings.hpp"
#include "archi/config/safety_settings.hpp"
#include "archi/model/machine.hpp"
#include "archi/model/workspace.hpp"

namespace archi {

struct MachineConfig {
  Machine machine;
  ControlSettings control;
  PlantSettings plant;
  HardwareSettings hardware;  ///< [hardware]: the Comedi wiring (--plant comedi, comedi-sim)
  HomingSettings homing;      ///< [homing]: for plants with incremental encoders
  PathSettings path;          ///< [motion]: how programs join feed moves (G64 / G61)
  SafetySettings safety;      ///< [safety]: the degraded stop on three drives
  WorkspaceMargin near;       ///< [workspace] near_*: how near a limit the console marks a path
};

/// A configuration that cannot be used: says which file, which key and what is wrong.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads and checks a configuration file. Throws ConfigError.
MachineConfig load_machine_config(const std::filesystem::path& file);

/// The same from text; `source` names it in errors. Throws ConfigError.
MachineConfig parse_machine_config(std::string_view text, std::string_view source);

/// The configuration a program uses when not given one, first found of: $ARCHI_CONFIG; the
/// source tree's resources/archi.toml when `executable` runs from this project's build tree;
/// /etc/archi/archi.toml; <prefix>/share/archi/archi.toml beside an installed `executable`.
/// Nothing: the compiled defaults apply.
std::optional<std::filesystem::path> find_machine_config(const std::filesystem::path& executable);

}  // namespace archi
