#pragma once
// Jogging by hand, with the safety rules learned from LinuxCNC's bug tracker
// (docs/design.md "Jog safety"): a continuous jog is a velocity with a short lease, renewed on
// a timer while a button or key is held (never per key event, so auto-repeat cannot flood the
// core); it stops when the window loses focus, the mode changes, or continuous and incremental
// are switched.
// An incremental jog is one small move.
#include <QObject>
#include <QString>
#include <QTimer>
#include <array>
#include <cstdint>

#include "archi/model/pose.hpp"

namespace archi::console {

class MachineLink;

enum class JogMode { continuous, incremental };
enum class JogAxis : int { x = 0, y = 1, theta = 2 };

class JogController : public QObject {
  Q_OBJECT
 public:
  /// Renewal period of a held jog; the lease sent is three periods, so one late renewal
  /// does not stop the machine but a frozen console does within the lease.
  static constexpr int kRenew_ms = 50;
  static constexpr double kLease_s = 0.15;

  explicit JogController(MachineLink& link, QObject* parent = nullptr);

  /// Jog speed at 100 % override (m/s for x, y; rad/s for θ).
  void set_full_speed(double linear_mps, double angular_radps);
  double full_linear_speed() const { return full_linear_; }
  double full_angular_speed() const { return full_angular_; }
  void set_speed_override(double ratio);  ///< (0, 1]
  double speed_override() const { return override_; }
  /// Switching the mode stops any jog in progress.
  void set_mode(JogMode mode);
  JogMode mode() const { return mode_; }
  void set_step(double linear_m, double angular_rad);

  /// A button or key went down / up. direction +1 or −1.
  void press(JogAxis axis, int direction);
  void release(JogAxis axis, int direction);
  /// Stops a continuous jog now (sends zero velocity) and says why.
  void stop(const QString& why);

  bool jogging() const { return held_ != std::array<int, 3>{0, 0, 0}; }
  /// Jog commands sent (renewals included) since construction: what the core saw.
  std::uint64_t jog_commands_sent() const { return jog_commands_; }
  std::uint64_t step_commands_sent() const { return step_commands_; }

 signals:
  void message(const QString& text);
  void joggingChanged(bool jogging);

 private:
  PoseRate velocity() const;
  void send_velocity();
  void step(JogAxis axis, int direction);

  MachineLink& link_;
  JogMode mode_ = JogMode::continuous;
  std::array<int, 3> held_{0, 0, 0};
  double full_linear_ = 0.25;
  double full_angular_ = kPi;
  double override_ = 0.2;
  double step_linear_ = 0.001;
  double step_angular_ = radians(1.0);
  QTimer renew_;
  std::uint64_t jog_commands_ = 0;
  std::uint64_t step_commands_ = 0;
};

}  // namespace archi::console
