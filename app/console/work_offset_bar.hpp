#pragma once
// The work coordinates under the mechanism view: the active system (G54..G59), its zero in
// machine coordinates with the G92 shift, where the nacelle is in it, and "Touch off…", which
// after a confirmation makes the current pose the active system's zero. The backplot and the
// pose readout above stay in machine coordinates.
#include <QWidget>
#include <optional>

#include "archi/protocol/status.hpp"

class QPushButton;

namespace archi::console {

class LiveText;

class WorkOffsetBar : public QWidget {
  Q_OBJECT
 public:
  explicit WorkOffsetBar(QWidget* parent = nullptr);

  /// From the core's status: the table, the measured pose and whether offsets may change.
  void show_status(const StatusSnapshot& s);
  /// No core: nothing to show, nothing to touch off.
  void show_disconnected();

  QPushButton* touch_off_button() const { return touch_off_; }
  QString text() const;

 signals:
  /// Confirmed: set work system `system` (1..6) to `offset` (machine coordinates).
  void touchOffRequested(int system, const archi::Pose& offset);

 private:
  void confirm_touch_off();

  LiveText* text_ = nullptr;
  QPushButton* touch_off_ = nullptr;
  std::optional<StatusSnapshot> status_;
};

}  // namespace archi::console
