#include "state_bar.hpp"

#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include "drive_lamps.hpp"
#include "qt_text.hpp"

namespace archi::console {
namespace {

QString badge(const QString& text, const QString& background, const QString& color = "white") {
  return QString("<span style='background:%1; color:%2; font-weight:bold'>&nbsp;%3&nbsp;</span>")
      .arg(background, color, text.toHtmlEscaped());
}

QString state_color(CoreState s) {
  switch (s) {
    case CoreState::disabled:
      return "#707070";
    case CoreState::enabled:
      return "#1e7a32";
    case CoreState::jogging:
    case CoreState::moving:
      return "#1f5fb4";
    case CoreState::stopping:
      return "#c86400";
    case CoreState::fault:
      return "#b00000";
  }
  return "#707070";
}

}  // namespace

StateBar::StateBar(QWidget* parent) : QWidget(parent) {
  setAutoFillBackground(true);
  QPalette pal = palette();
  pal.setColor(QPalette::Window, QColor(236, 238, 242));
  setPalette(pal);

  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(8, 4, 8, 4);

  auto* info = new QGridLayout();
  info->setHorizontalSpacing(14);
  info->setVerticalSpacing(2);
  connection_ = new QLabel();
  realtime_ = new QLabel();
  loop_ = new QLabel();
  state_ = new QLabel();
  QFont big = state_->font();
  big.setPointSize(big.pointSize() + 5);
  state_->setFont(big);
  // Fixed to the widest state: a new state (several a second while moving) must not lay out
  // the window again.
  QSize widest(130, 0);
  for (int k = 0; k < kCoreStates; ++k) {
    const auto st = static_cast<CoreState>(k);
    state_->setText(badge(qt_text(state_name(st)).toUpper(), state_color(st)));
    widest = widest.expandedTo(state_->sizeHint());
  }
  state_->setText(badge("OFFLINE", "#b00000"));
  state_->setFixedSize(widest.expandedTo(state_->sizeHint()));
  fault_ = new QLabel();
  fault_->setWordWrap(true);
  message_ = new QLabel();
  message_->setWordWrap(true);
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  info->addWidget(state_, 0, 0, 2, 1, Qt::AlignVCenter);
  info->addWidget(connection_, 0, 1);
  info->addWidget(realtime_, 0, 2);
  info->addWidget(loop_, 0, 3);
  homing_ = new QLabel();
  homing_->setVisible(false);
  info->addWidget(homing_, 0, 4);
  lamps_ = new DriveLamps();
  lamps_->setVisible(false);
  info->addWidget(lamps_, 1, 4, 2, 1, Qt::AlignTop);
  info->addWidget(fault_, 1, 1, 1, 3);
  info->addWidget(message_, 2, 1, 1, 3);
  info->setColumnStretch(1, 1);
  layout->addLayout(info, 1);

  reset_ = new QPushButton("Reset fault");
  enable_ = new QPushButton("Enable");
  disable_ = new QPushButton("Disable");
  home_ = new QPushButton("Home");
  home_->setVisible(false);
  home_->setToolTip(
      "Run the homing sequence: all drives slowly toward -x to their home switches, then the safe "
      "pose");
  for (QPushButton* b : {reset_, enable_, disable_, home_}) {
    b->setMinimumSize(88, 44);
    layout->addWidget(b);
  }
  estop_ = new QPushButton("E-STOP\nEsc / F1");
  estop_->setMinimumSize(140, 58);
  estop_->setFocusPolicy(Qt::NoFocus);
  estop_->setStyleSheet(
      "QPushButton { background: #d00000; color: white; font-weight: bold; font-size: 16pt;"
      " border: 3px solid #ffd200; border-radius: 6px; }"
      "QPushButton:pressed { background: #900000; }");
  layout->addWidget(estop_);

  connect(estop_, &QPushButton::clicked, this, &StateBar::estopRequested);
  connect(enable_, &QPushButton::clicked, this, &StateBar::enableRequested);
  connect(disable_, &QPushButton::clicked, this, &StateBar::disableRequested);
  connect(reset_, &QPushButton::clicked, this, &StateBar::resetRequested);
  connect(home_, &QPushButton::clicked, this, &StateBar::homeRequested);
  show_disconnected("not connected yet");
}

void StateBar::show_connected(const QString& shm_name, const StatusSnapshot& s,
                              std::uint64_t telemetry_dropped) {
  connection_->setText(QString("%1 core '%2' (pid %3): %4")
                           .arg(badge("CONNECTED", "#1e7a32"))
                           .arg(shm_name.toHtmlEscaped())
                           .arg(s.core_pid)
                           .arg(qt_text(s.plant_name()).toHtmlEscaped()));
  realtime_->setText(s.realtime ? badge("REAL-TIME", "#1e7a32")
                                : badge("NOT REAL-TIME", "#c86400"));
  realtime_->setToolTip(qt_text(s.realtime_message()));
  loop_->setText(
      QString("overruns %1 · telemetry lost %2").arg(s.loop.overruns).arg(telemetry_dropped));
  loop_->setToolTip(QString("wake-up latency p99 %1 µs, max %2 µs; compute p99 %3 µs")
                        .arg(s.loop.wake_latency.p99_us, 0, 'f', 1)
                        .arg(s.loop.wake_latency.max_us, 0, 'f', 1)
                        .arg(s.loop.compute.p99_us, 0, 'f', 1));
  state_->setText(badge(qt_text(state_name(s.state)).toUpper(), state_color(s.state)));
  if (s.fault != FaultCode::none) {
    fault_->setText(QString("<b style='color:#b00000'>Fault (%1):</b> %2 — clear the cause, then "
                            "Reset.")
                        .arg(qt_text(fault_name(s.fault)).toHtmlEscaped(),
                             qt_text(s.fault_message()).toHtmlEscaped()));
  } else if (!fault_->text().isEmpty()) {
    fault_->clear();  // QLabel::clear() always relays out: only when there is text to clear
  }
  const bool at_rest = s.state == CoreState::disabled || s.state == CoreState::enabled ||
                       s.state == CoreState::fault;
  reset_->setEnabled(s.fault != FaultCode::none && at_rest);
  enable_->setEnabled(s.state == CoreState::disabled && s.fault == FaultCode::none);
  disable_->setEnabled(s.state == CoreState::enabled);
  // Homing: shown only where the plant needs it (a simulated plant is homed from the start).
  const bool needs_homing = !s.homed || s.homing != 0 || qt_text(s.plant_name()).contains("Comedi");
  homing_->setVisible(needs_homing);
  home_->setVisible(needs_homing);
  homing_->setText(s.homing != 0 ? badge("HOMING", "#c86400")
                   : s.homed     ? badge("HOMED", "#1e7a32")
                                 : badge("NOT HOMED", "#c86400"));
  homing_->setToolTip(qt_text(s.homing_message()));
  home_->setEnabled(s.state == CoreState::enabled && s.homing == 0);
  const bool wired = DriveLamps::any_wired(s.inputs);
  if (lamps_->isHidden() == wired) lamps_->setVisible(wired);
  lamps_->show_inputs(s.inputs);
}

QString StateBar::homing_text() const { return homing_->text(); }

void StateBar::show_disconnected(const QString& why) {
  connection_->setText(badge("NO CORE", "#b00000") +
                       " all commands disabled: " + why.toHtmlEscaped());
  realtime_->clear();
  loop_->clear();
  state_->setText(badge("OFFLINE", "#b00000"));
  fault_->clear();
  for (QPushButton* b : {reset_, enable_, disable_, home_}) b->setEnabled(false);
}

void StateBar::show_message(const QString& text, bool alarm) {
  message_->setText(alarm ? "<span style='color:#b00000'>" + text.toHtmlEscaped() + "</span>"
                          : text.toHtmlEscaped());
}

QString StateBar::state_text() const { return state_->text(); }
QString StateBar::connection_text() const { return connection_->text(); }
QString StateBar::message_text() const { return message_->text(); }

}  // namespace archi::console
