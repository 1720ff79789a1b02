#pragma once
// Always visible at the top: connection, real-time or not, loop overruns, telemetry lost,
// machine state, the plant under it (SIMULATED / SIMULATED BOARD / HARDWARE, as large as the
// state and each in its own colour: plant_kind.hpp), the latched fault with its Reset,
// Enable / Disable, the last refusal, and the E-STOP button (also on Esc and F1,
// application-wide). On a plant with incremental encoders, HOMED / NOT HOMED / HOMING, the
// Home button and what homing does or how it ended; where inputs are wired, the e-stop chain
// and each drive's inputs as lamps (drive_lamps.hpp).
#include <QWidget>
#include <optional>

#include "archi/protocol/status.hpp"
#include "plant_kind.hpp"

class QLabel;
class QPushButton;

namespace archi::console {

class DriveLamps;
class LiveText;

class StateBar : public QWidget {
  Q_OBJECT
 public:
  explicit StateBar(QWidget* parent = nullptr);

  void show_connected(const QString& shm_name, const StatusSnapshot& status,
                      std::uint64_t telemetry_dropped);
  void show_disconnected(const QString& why);
  /// A line under the state: the last refusal or event, in words.
  void show_message(const QString& text, bool alarm);

  QPushButton* estop_button() const { return estop_; }
  QPushButton* enable_button() const { return enable_; }
  QPushButton* disable_button() const { return disable_; }
  QPushButton* reset_button() const { return reset_; }
  QPushButton* home_button() const { return home_; }
  QString homing_text() const;
  /// "Homing: " and the core's account of it ("homing: all drives toward -x at ...",
  /// "homed, at the safe pose", "homing failed: ...").
  QString homing_activity() const;
  /// The plant badge's text (HTML), empty while no core answers.
  QString plant_text() const;
  QString state_text() const;
  QString connection_text() const;
  QString message_text() const;

 signals:
  void estopRequested();
  void enableRequested();
  void disableRequested();
  void resetRequested();
  void homeRequested();

 private:
  QLabel* connection_ = nullptr;
  QLabel* realtime_ = nullptr;
  QLabel* loop_ = nullptr;
  QLabel* state_ = nullptr;
  QLabel* fault_ = nullptr;
  QLabel* message_ = nullptr;
  QLabel* homing_ = nullptr;
  LiveText* homing_text_ = nullptr;
  QLabel* plant_ = nullptr;
  std::optional<PlantKind> plant_shown_;
  DriveLamps* lamps_ = nullptr;
  QPushButton* reset_ = nullptr;
  QPushButton* enable_ = nullptr;
  QPushButton* disable_ = nullptr;
  QPushButton* home_ = nullptr;
  QPushButton* estop_ = nullptr;
};

}  // namespace archi::console
