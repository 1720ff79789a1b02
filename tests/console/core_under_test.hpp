#pragma once
// A real archi-rtcore with the simulated plant, started for one test under a name of its own,
// and the console's window connected to it.
#include <gtest/gtest.h>

#include <QProcess>
#include <QString>
#include <QTemporaryDir>
#include <memory>

#include "archi/config/machine_config.hpp"
#include "machine_link.hpp"
#include "main_window.hpp"

namespace archi::console::testing {

class CoreUnderTest {
 public:
  /// The machine configuration the tests run by default.
  static constexpr const char* kConfig = ARCHI_SOURCE_DIR "/resources/archi.toml";
  /// archi-rtcore --plant `plant` ("sim", or "comedi-sim" for a core that needs homing)
  /// --config `config`.
  explicit CoreUnderTest(const QString& plant = "sim", const QString& config = kConfig);
  ~CoreUnderTest();
  const QString& shm_name() const { return name_; }
  qint64 pid() const { return process_.processId(); }
  /// SIGKILL: the core dies without cleaning up, as in a crash.
  void kill_hard();

 private:
  QString name_;
  QTemporaryDir state_dir_;  ///< its work offsets, never the user's
  QProcess process_;
};

/// A window on a fresh core, connected, at the simulated plant's start pose.
class ConsoleOnCore : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  /// Clicks Enable and waits for the core to hold.
  void enable();
  /// Waits until the core holds (enabled, not moving).
  bool wait_at_rest(int timeout_ms = 5000);
  const StatusSnapshot& status() const { return link_->status(); }
  Pose measured() const;
  Pose setpoint() const;

  /// The core's and the window's configuration: a fixture may set another before SetUp().
  QString config_file_ = CoreUnderTest::kConfig;
  MachineConfig config_;
  std::unique_ptr<CoreUnderTest> core_;
  std::unique_ptr<MachineLink> link_;
  std::unique_ptr<MainWindow> window_;
};

}  // namespace archi::console::testing
