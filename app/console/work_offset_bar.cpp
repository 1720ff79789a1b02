#include "work_offset_bar.hpp"

#include <QHBoxLayout>
#include <QMessageBox>
#include <QPushButton>

#include "live_text.hpp"
#include "qt_text.hpp"

namespace archi::console {

namespace {

QString pose_mm_deg(const Pose& x) {
  return QString("x %1 mm, y %2 mm, θ %3°")
      .arg(fixed(x.x() * 1000.0, 3), fixed(x.y() * 1000.0, 3), fixed(degrees(x.z()), 3));
}

/// Offsets change only at rest (the core refuses them otherwise).
bool at_rest(const StatusSnapshot& s) {
  const bool state_ok = s.state == CoreState::disabled || s.state == CoreState::enabled ||
                        s.state == CoreState::fault;
  return state_ok && s.program != ProgramState::running && s.program != ProgramState::paused &&
         s.homing == 0;
}

}  // namespace

WorkOffsetBar::WorkOffsetBar(QWidget* parent) : QWidget(parent) {
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(4, 0, 4, 0);
  // Two lines (the system and its zero; where the nacelle is in it and where the offsets are
  // kept): one did not fit a 1600 px window. A long state-file path is elided, not wrapped.
  text_ = new LiveText(2);
  text_->setObjectName("workOffsetText");
  touch_off_ = new QPushButton("Touch off…");
  touch_off_->setObjectName("touchOff");
  touch_off_->setToolTip(
      "Make the nacelle's current pose the zero of the active work system (programs run "
      "relative to it); asks first");
  layout->addWidget(text_, 1);
  layout->addWidget(touch_off_);
  connect(touch_off_, &QPushButton::clicked, this, &WorkOffsetBar::confirm_touch_off);
  show_disconnected();
}

QString WorkOffsetBar::text() const { return text_->text(); }

void WorkOffsetBar::show_status(const StatusSnapshot& s) {
  status_ = s;
  const WorkOffsets& w = s.work_offsets;
  const Pose here = from_wire(s.pose) - w.shift();
  text_->set_text(QString("%1 active — work zero at %2%3\nnacelle at X %4 Y %5 C %6 · %7")
                      .arg(qt_text(work_system_name(w.active)), pose_mm_deg(w.shift()),
                           from_wire(w.g92).isZero() ? QString() : QString(" (with G92)"),
                           fixed(here.x() * 1000.0, 3), fixed(here.y() * 1000.0, 3),
                           fixed(degrees(here.z()), 3), qt_text(s.work_offsets_message())),
                  "The mechanism view, its pose readout and the program's backplot stay in "
                  "machine coordinates.");
  touch_off_->setText(QString("Touch off %1…").arg(qt_text(work_system_name(w.active))));
  touch_off_->setEnabled(at_rest(s));
}

void WorkOffsetBar::show_disconnected() {
  status_.reset();
  text_->set_text("work offsets: no core");
  touch_off_->setText("Touch off…");
  touch_off_->setEnabled(false);
}

void WorkOffsetBar::confirm_touch_off() {
  if (!status_) return;
  const StatusSnapshot s = *status_;
  const int system = s.work_offsets.active;
  const Pose here = from_wire(s.pose);
  const QString name = qt_text(work_system_name(system));
  QMessageBox ask(QMessageBox::Question, "Touch off?",
                  QString("Make the current pose the zero of %1?").arg(name), QMessageBox::NoButton,
                  this);
  ask.setObjectName("touchOffConfirm");
  ask.setInformativeText(
      QString("%1's zero moves from %2 to %3 (machine coordinates). Programs in %1 then run "
              "relative to it; a program already loaded is checked again.")
          .arg(name,
               pose_mm_deg(from_wire(s.work_offsets.system[static_cast<std::size_t>(system - 1)])),
               pose_mm_deg(touch_off(s.work_offsets, system, here))));
  QPushButton* yes = ask.addButton(QString("Touch off %1").arg(name), QMessageBox::AcceptRole);
  ask.addButton(QMessageBox::Cancel);
  ask.setDefaultButton(yes);
  ask.exec();
  // The status went on meanwhile: touch off where the nacelle is now, if nothing else changed.
  if (ask.clickedButton() != yes || !status_ || !at_rest(*status_) ||
      status_->work_offsets.active != system)
    return;
  emit touchOffRequested(system,
                         touch_off(status_->work_offsets, system, from_wire(status_->pose)));
}

}  // namespace archi::console
