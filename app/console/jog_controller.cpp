#include "jog_controller.hpp"

#include <algorithm>
#include <cmath>

#include "archi/protocol/command.hpp"
#include "archi/trajectory/path.hpp"
#include "machine_link.hpp"
#include "qt_text.hpp"

namespace archi::console {
namespace {
constexpr double kMinStepDuration_s = 0.1;
}

JogController::JogController(MachineLink& link, QObject* parent) : QObject(parent), link_(link) {
  renew_.setInterval(kRenew_ms);
  renew_.setTimerType(Qt::PreciseTimer);
  connect(&renew_, &QTimer::timeout, this, &JogController::send_velocity);
}

void JogController::set_full_speed(double linear_mps, double angular_radps) {
  full_linear_ = linear_mps;
  full_angular_ = angular_radps;
}

void JogController::set_speed_override(double ratio) {
  override_ = std::clamp(ratio, 0.01, 1.0);
  if (jogging()) send_velocity();  // the new speed at once
}

void JogController::set_mode(JogMode mode) {
  if (mode == mode_) return;
  if (jogging())
    stop(mode == JogMode::incremental ? "jog stopped: switched to incremental"
                                      : "jog stopped: switched to continuous");
  mode_ = mode;
}

void JogController::set_step(double linear_m, double angular_rad) {
  step_linear_ = linear_m;
  step_angular_ = angular_rad;
}

PoseRate JogController::velocity() const {
  const double v = full_linear_ * override_, w = full_angular_ * override_;
  return PoseRate(held_[0] * v, held_[1] * v, held_[2] * w);
}

void JogController::press(JogAxis axis, int direction) {
  const int d = direction > 0 ? 1 : -1;
  if (mode_ == JogMode::incremental) {
    step(axis, d);
    return;
  }
  const bool was = jogging();
  held_[static_cast<std::size_t>(axis)] = d;
  send_velocity();
  if (!renew_.isActive()) renew_.start();
  if (!was) emit joggingChanged(true);
}

void JogController::release(JogAxis axis, int direction) {
  if (mode_ != JogMode::continuous) return;
  int& h = held_[static_cast<std::size_t>(axis)];
  if (h != (direction > 0 ? 1 : -1)) return;
  h = 0;
  send_velocity();
  if (!jogging()) {
    renew_.stop();
    emit joggingChanged(false);
  }
}

void JogController::stop(const QString& why) {
  if (!jogging()) return;
  held_ = {0, 0, 0};
  renew_.stop();
  send_velocity();
  emit message(why);
  emit joggingChanged(false);
}

void JogController::send_velocity() {
  ++jog_commands_;
  link_.send(Command::jog(velocity(), kLease_s), this, [this](const CommandReply& r) {
    if (r.accepted || !jogging()) return;
    held_ = {0, 0, 0};
    renew_.stop();
    emit message(QString("jog refused: %1").arg(qt_text(r.message())));
    emit joggingChanged(false);
  });
}

void JogController::step(JogAxis axis, int direction) {
  const auto& sample = link_.latest();
  if (!sample) {
    emit message("no live pose to step from");
    return;
  }
  const Pose from = from_wire(sample->desired);
  Pose to = from;
  const int a = static_cast<int>(axis);
  to[a] += direction * (axis == JogAxis::theta ? step_angular_ : step_linear_);
  const Segment s = line_segment(from, to, 1.0, Profile::quintic);
  const double duration =
      std::max(kMinStepDuration_s,
               duration_for_speed(s, full_linear_ * override_, full_angular_ * override_));
  ++step_commands_;
  link_.send(Command::move(to, duration, Profile::quintic), this, [this](const CommandReply& r) {
    if (!r.accepted) emit message(QString("step refused: %1").arg(qt_text(r.message())));
  });
}

}  // namespace archi::console
