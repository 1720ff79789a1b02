#pragma once
// Starting a core with the simulated plant when none runs, so that one command gives a
// working machine on a laptop; stopping it again when the console exits. On a machine where
// the core is a service (an archi-rtcore systemd unit is installed) the console never starts
// one on its own: a console opened while the service restarts would take the segment's name
// and the service would then refuse to start.
#include <QProcess>
#include <QString>
#include <QStringList>

namespace archi::console {

/// archi-rtcore next to the console (install bindir or build tree), else on PATH. Empty if none.
QString find_core_executable();

/// The directories searched for an installed core service: /lib/systemd/system,
/// /usr/lib/systemd/system, /etc/systemd/system; ARCHI_CONSOLE_UNIT_DIRS (':'-separated)
/// replaces them (for tests).
QStringList core_unit_dirs();
/// The installed archi-rtcore.service unit file, or empty when there is none.
QString installed_core_unit();

class CoreLauncher {
 public:
  CoreLauncher() = default;
  ~CoreLauncher();  ///< stops the core it started
  CoreLauncher(const CoreLauncher&) = delete;
  CoreLauncher& operator=(const CoreLauncher&) = delete;

  /// Starts `executable --plant sim --shm-name NAME [--config FILE]`, its output going to
  /// the console's own. False (with `error` filled in) if the program cannot be started.
  bool start(const QString& executable, const QString& shm_name, const QString& config_file,
             QString* error);
  bool running() const;
  qint64 pid() const;
  /// SIGTERM, then SIGKILL after `grace_ms`. Nothing if none was started.
  void stop(int grace_ms = 2000);

 private:
  QProcess process_;
  bool started_ = false;
};

}  // namespace archi::console
