#include "state_bar.hpp"

#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include "drive_lamps.hpp"
#include "live_text.hpp"
#include "plant_kind.hpp"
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

/// Each kind its own colour, none of the states' (hardware: black on the e-stop's yellow).
QString plant_badge(PlantKind kind) {
  switch (kind) {
    case PlantKind::simulated:
      return badge(plant_badge_text(kind), "#00838f");
    case PlantKind::simulated_board:
      return badge(plant_badge_text(kind), "#6a1b9a");
    case PlantKind::hardware:
      return badge(plant_badge_text(kind), "#ffd200", "black");
  }
  return badge(plant_badge_text(kind), "#ffd200", "black");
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
  connection_->setWordWrap(true);  // a long machine name must not widen the window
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
  // Under the state, as large: what the core drives. Fixed to the widest kind, as the state.
  plant_ = new QLabel();
  plant_->setObjectName("plantBadge");
  plant_->setFont(big);
  QSize widest_plant(0, 0);
  for (PlantKind k : {PlantKind::simulated, PlantKind::simulated_board, PlantKind::hardware}) {
    plant_->setText(plant_badge(k));
    widest_plant = widest_plant.expandedTo(plant_->sizeHint());
  }
  plant_->clear();
  plant_->setFixedSize(widest_plant);
  fault_ = new QLabel();
  fault_->setWordWrap(true);
  message_ = new QLabel();
  message_->setWordWrap(true);
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  homing_ = new QLabel();
  homing_->setVisible(false);
  lamps_ = new DriveLamps();
  lamps_->setVisible(false);
  homing_text_ = new LiveText(1);  // elided to the bar's width, the whole text in its tooltip
  homing_text_->setObjectName("homingText");
  homing_text_->setVisible(false);
  // Row 0: the state (two rows high), connection, real-time, loop, homing. Under them the
  // lamps; under the state the plant, beside what homing does, the fault and the last message.
  // No row is wider than the first: the bar fits a 1600-pixel screen with every lamp shown.
  info->addWidget(state_, 0, 0, 2, 1, Qt::AlignVCenter);
  info->addWidget(connection_, 0, 1);
  info->addWidget(realtime_, 0, 2);
  info->addWidget(loop_, 0, 3);
  info->addWidget(homing_, 0, 4);
  info->addWidget(lamps_, 1, 1, 1, 4, Qt::AlignLeft);
  info->addWidget(plant_, 2, 0, 3, 1, Qt::AlignTop);
  info->addWidget(homing_text_, 2, 1, 1, 4);
  info->addWidget(fault_, 3, 1, 1, 4);
  info->addWidget(message_, 4, 1, 1, 4);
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
  const PlantKind kind = plant_kind(s);
  if (!plant_shown_ || *plant_shown_ != kind) {
    plant_shown_ = kind;
    plant_->setText(plant_badge(kind));
    plant_->setToolTip(kind == PlantKind::hardware
                           ? "The core drives the machine: " + qt_text(s.plant_name())
                           : "Nothing moves: the core drives " + qt_text(s.plant_name()));
  }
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
  const bool needs_homing = !s.homed || s.homing != 0 || kind != PlantKind::simulated;
  if (homing_->isHidden() == needs_homing) {
    homing_->setVisible(needs_homing);
    homing_text_->setVisible(needs_homing);
    home_->setVisible(needs_homing);
  }
  homing_->setText(s.homing != 0 ? badge("HOMING", "#c86400")
                   : s.homed     ? badge("HOMED", "#1e7a32")
                                 : badge("NOT HOMED", "#c86400"));
  homing_->setToolTip(qt_text(s.homing_message()));
  // What homing does, or how it ended (a new text only repaints).
  homing_text_->set_text("Homing: " + qt_text(s.homing_message()));
  home_->setEnabled(s.state == CoreState::enabled && s.homing == 0);
  const bool wired = DriveLamps::any_wired(s.inputs);
  if (lamps_->isHidden() == wired) lamps_->setVisible(wired);
  lamps_->show_inputs(s.inputs);
}

QString StateBar::homing_text() const { return homing_->text(); }
QString StateBar::homing_activity() const { return homing_text_->text(); }
QString StateBar::plant_text() const { return plant_->text(); }

void StateBar::show_disconnected(const QString& why) {
  connection_->setText(badge("NO CORE", "#b00000") +
                       " all commands disabled: " + why.toHtmlEscaped());
  realtime_->clear();
  loop_->clear();
  state_->setText(badge("OFFLINE", "#b00000"));
  plant_->clear();  // unknown until a core answers again
  plant_shown_.reset();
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
