#pragma once
// The machine's hardware inputs as lamps, in the state bar: the external e-stop chain, then
// for each drive its amplifier fault, limit switch, home switch and encoder fault inputs
// (StatusSnapshot::inputs). Green: wired and quiet; red: a fault or a limit; amber: the home
// switch is active (where the drive sits, not a fault); grey: not wired. Shown only where the
// plant wires any input (a simulated board or real drives). A change only repaints: no
// layout, whatever the rate of the status.
#include <QString>
#include <QWidget>

#include "archi/protocol/status.hpp"

namespace archi::console {

class DriveLamps : public QWidget {
  Q_OBJECT
 public:
  explicit DriveLamps(QWidget* parent = nullptr);

  void show_inputs(const DriveInputs& inputs);
  /// Whether any input is wired (the lamps are worth showing).
  static bool any_wired(const DriveInputs& inputs);
  /// The lamps in words, for the tooltip and for tests: "e-stop chain closed; drive 1:
  /// amplifier ok, limit off, home off, encoder ok; ...", "not wired" where an input is not.
  QString describe() const;

  QSize sizeHint() const override;

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  DriveInputs inputs_{};
};

}  // namespace archi::console
