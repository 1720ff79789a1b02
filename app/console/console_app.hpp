#pragma once
// archi-console as a program: its command line, where its machine configuration comes from,
// starting a core when none runs, and the unattended modes (screenshot, demo). The display
// benchmarks are archi-console-bench's (tests/bench), not the shipped console's.
#include <QString>
#include <QStringList>
#include <optional>

#include "archi/config/machine_config.hpp"

namespace archi::console {

/// Whether the console starts a simulated core (archi-rtcore --plant sim) when none runs.
enum class CoreStart {
  automatic,  ///< only where no archi-rtcore service is installed (installed_core_unit())
  always,     ///< --start-core
  never,      ///< --no-start-core
};

struct ConsoleOptions {
  QString shm_name = "archi";
  CoreStart start_core = CoreStart::automatic;
  QString config;           ///< --config; empty: searched (find_config_file)
  QString program;          ///< --program FILE: loaded at start
  QString screenshot;       ///< --screenshot FILE: write a PNG of the window and exit
  bool demo = false;        ///< enable and run the paper's move first
  QString tab = "machine";  ///< --tab machine|comparison
  /// --feed-planning programmed|time-optimal: the Program tab's feed, over the
  /// configuration's [motion] feed_planning; empty: the configuration's.
  QString feed_planning;
};

/// Parses the arguments (after QApplication took its own). Nothing, with `error` set (or
/// empty after --help / --version printed), when the console should not start.
std::optional<ConsoleOptions> parse_console_options(const QStringList& arguments, QString* error);

/// --config if given, else resources/archi.toml next to the install (../share/archi/) or
/// in the source tree, then /etc/archi/archi.toml: the same search as archi-rtcore's.
/// Empty when none exists (the compiled defaults apply).
QString find_config_file(const QString& given);

/// Whether to start a core when none answers, and if not, what to tell the operator.
bool should_start_core(CoreStart mode, QString* why_not);

/// Runs the console; returns the process exit code.
int run_console(int argc, char** argv);

}  // namespace archi::console
