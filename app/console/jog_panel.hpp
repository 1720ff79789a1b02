#pragma once
// The Jog tab: mode, step sizes, speed override and a −/+ pair per axis. While the tab is
// shown and the window active, the arrow keys jog x and y and Page Up / Page Down jog θ;
// key auto-repeat is ignored, and hiding the tab or deactivating the window stops the jog.
#include <QWidget>

#include "jog_controller.hpp"

class QButtonGroup;
class QComboBox;
class QLabel;
class QPushButton;
class QRadioButton;
class QSlider;

namespace archi::console {

class JogPanel : public QWidget {
  Q_OBJECT
 public:
  JogPanel(JogController& jog, QWidget* parent = nullptr);
  ~JogPanel() override;

  QPushButton* button(JogAxis axis, int direction) const;
  QRadioButton* continuous_button() const { return continuous_; }
  QRadioButton* incremental_button() const { return incremental_; }
  QSlider* speed_slider() const { return speed_; }
  /// Enables or greys out every control (no core, or the machine not enabled).
  void set_commands_enabled(bool on);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void hideEvent(QHideEvent* event) override;

 private:
  void apply_step();
  void apply_speed();
  bool jog_key(int key, JogAxis& axis, int& direction) const;

  JogController& jog_;
  QRadioButton* continuous_ = nullptr;
  QRadioButton* incremental_ = nullptr;
  QComboBox* linear_step_ = nullptr;
  QComboBox* angular_step_ = nullptr;
  QSlider* speed_ = nullptr;
  QLabel* speed_text_ = nullptr;
  QLabel* message_ = nullptr;
  QPushButton* buttons_[3][2] = {};
};

}  // namespace archi::console
