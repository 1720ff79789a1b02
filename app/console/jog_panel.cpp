#include "jog_panel.hpp"

#include <QApplication>
#include <QButtonGroup>
#include <QComboBox>
#include <QGridLayout>
#include <QGroupBox>
#include <QKeyEvent>
#include <QLabel>
#include <QPushButton>
#include <QRadioButton>
#include <QSlider>
#include <QVBoxLayout>

#include "palette.hpp"

namespace archi::console {

JogPanel::JogPanel(JogController& jog, QWidget* parent) : QWidget(parent), jog_(jog) {
  auto* layout = new QVBoxLayout(this);

  auto* mode_box = new QGroupBox("Mode");
  auto* mode_layout = new QGridLayout(mode_box);
  continuous_ = new QRadioButton("Continuous (while held)");
  incremental_ = new QRadioButton("Incremental (one step per press)");
  continuous_->setChecked(true);
  auto* group = new QButtonGroup(this);
  group->addButton(continuous_);
  group->addButton(incremental_);
  mode_layout->addWidget(continuous_, 0, 0, 1, 2);
  mode_layout->addWidget(incremental_, 1, 0, 1, 2);
  linear_step_ = new QComboBox();
  for (const char* s : {"10", "1", "0.1", "0.01"})
    linear_step_->addItem(QString("%1 mm").arg(s), QString(s).toDouble());
  linear_step_->setCurrentIndex(1);
  angular_step_ = new QComboBox();
  for (const char* s : {"10", "1", "0.1"})
    angular_step_->addItem(QString("%1°").arg(s), QString(s).toDouble());
  angular_step_->setCurrentIndex(1);
  mode_layout->addWidget(new QLabel("Step x, y"), 2, 0);
  mode_layout->addWidget(linear_step_, 2, 1);
  mode_layout->addWidget(new QLabel("Step θ"), 3, 0);
  mode_layout->addWidget(angular_step_, 3, 1);
  layout->addWidget(mode_box);

  auto* speed_box = new QGroupBox("Speed override");
  auto* speed_layout = new QVBoxLayout(speed_box);
  speed_ = new QSlider(Qt::Horizontal);
  speed_->setRange(1, 100);
  speed_->setValue(static_cast<int>(jog.speed_override() * 100.0 + 0.5));
  speed_->setFocusPolicy(Qt::NoFocus);
  speed_text_ = new QLabel();
  speed_layout->addWidget(speed_);
  speed_layout->addWidget(speed_text_);
  layout->addWidget(speed_box);

  auto* axes_box = new QGroupBox("Jog");
  auto* axes = new QGridLayout(axes_box);
  const char* names[3] = {"X", "Y", "θ"};
  const char* keys[3][2] = {{"←", "→"}, {"↓", "↑"}, {"PgDn", "PgUp"}};
  for (int a = 0; a < 3; ++a) {
    auto* name = new QLabel(names[a]);
    QFont f = name->font();
    f.setPointSize(f.pointSize() + 3);
    f.setBold(true);
    name->setFont(f);
    name->setStyleSheet(QString("color: %1").arg(axis_color(a).name()));
    axes->addWidget(name, a, 0, Qt::AlignCenter);
    for (int d = 0; d < 2; ++d) {
      auto* b = new QPushButton(QString("%1  %2").arg(d == 0 ? "−" : "+").arg(keys[a][d]));
      b->setMinimumSize(84, 40);
      b->setFocusPolicy(Qt::NoFocus);
      const auto axis = static_cast<JogAxis>(a);
      const int direction = d == 0 ? -1 : 1;
      connect(b, &QPushButton::pressed, this,
              [this, axis, direction] { jog_.press(axis, direction); });
      connect(b, &QPushButton::released, this,
              [this, axis, direction] { jog_.release(axis, direction); });
      axes->addWidget(b, a, 1 + d);
      buttons_[a][d] = b;
    }
  }
  layout->addWidget(axes_box);
  message_ = new QLabel("Keys (this tab shown): ← → x, ↓ ↑ y, PgDn PgUp θ");
  message_->setWordWrap(true);
  layout->addWidget(message_);
  layout->addStretch(1);

  connect(continuous_, &QRadioButton::toggled, this, [this](bool on) {
    jog_.set_mode(on ? JogMode::continuous : JogMode::incremental);
    linear_step_->setEnabled(!on);
    angular_step_->setEnabled(!on);
  });
  linear_step_->setEnabled(false);
  angular_step_->setEnabled(false);
  connect(linear_step_, &QComboBox::currentIndexChanged, this, &JogPanel::apply_step);
  connect(angular_step_, &QComboBox::currentIndexChanged, this, &JogPanel::apply_step);
  connect(speed_, &QSlider::valueChanged, this, &JogPanel::apply_speed);
  connect(&jog_, &JogController::message, message_, &QLabel::setText);
  apply_step();
  apply_speed();
  qApp->installEventFilter(this);
}

JogPanel::~JogPanel() { qApp->removeEventFilter(this); }

QPushButton* JogPanel::button(JogAxis axis, int direction) const {
  return buttons_[static_cast<int>(axis)][direction > 0 ? 1 : 0];
}

void JogPanel::set_commands_enabled(bool on) {
  for (auto& row : buttons_)
    for (QPushButton* b : row) b->setEnabled(on);
  if (!on) jog_.stop("jog stopped: commands are not available");
}

void JogPanel::apply_step() {
  jog_.set_step(linear_step_->currentData().toDouble() / 1000.0,
                radians(angular_step_->currentData().toDouble()));
}

void JogPanel::apply_speed() {
  jog_.set_speed_override(speed_->value() / 100.0);
  const double r = jog_.speed_override();
  speed_text_->setText(QString("%1 %: %2 mm/s, %3°/s")
                           .arg(speed_->value())
                           .arg(jog_.full_linear_speed() * r * 1000.0, 0, 'f', 0)
                           .arg(degrees(jog_.full_angular_speed() * r), 0, 'f', 0));
}

bool JogPanel::jog_key(int key, JogAxis& axis, int& direction) const {
  switch (key) {
    case Qt::Key_Left:
      axis = JogAxis::x;
      direction = -1;
      return true;
    case Qt::Key_Right:
      axis = JogAxis::x;
      direction = 1;
      return true;
    case Qt::Key_Down:
      axis = JogAxis::y;
      direction = -1;
      return true;
    case Qt::Key_Up:
      axis = JogAxis::y;
      direction = 1;
      return true;
    case Qt::Key_PageDown:
      axis = JogAxis::theta;
      direction = -1;
      return true;
    case Qt::Key_PageUp:
      axis = JogAxis::theta;
      direction = 1;
      return true;
    default:
      return false;
  }
}

bool JogPanel::eventFilter(QObject* watched, QEvent* event) {
  switch (event->type()) {
    case QEvent::WindowDeactivate:
      if (watched == window()) jog_.stop("jog stopped: the window lost focus");
      return false;
    case QEvent::ApplicationStateChange:
      if (QGuiApplication::applicationState() != Qt::ApplicationActive)
        jog_.stop("jog stopped: the console lost focus");
      return false;
    case QEvent::KeyPress:
    case QEvent::KeyRelease: {
      if (!isVisible() || !window()->isActiveWindow()) return false;
      auto* key = static_cast<QKeyEvent*>(event);
      JogAxis axis;
      int direction;
      if (!jog_key(key->key(), axis, direction)) return false;
      if (!button(axis, direction)->isEnabled()) return true;
      // Auto-repeat press/release pairs are the OS repeating a held key: the lease timer
      // already renews the jog, so they are swallowed, never forwarded to the core.
      if (!key->isAutoRepeat()) {
        if (event->type() == QEvent::KeyPress)
          jog_.press(axis, direction);
        else
          jog_.release(axis, direction);
      }
      return true;
    }
    default:
      return false;
  }
}

void JogPanel::hideEvent(QHideEvent* event) {
  jog_.stop("jog stopped: the Jog tab was left");
  QWidget::hideEvent(event);
}

}  // namespace archi::console
