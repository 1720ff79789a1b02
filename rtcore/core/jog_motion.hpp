#pragma once
// The jog as the core runs it (docs/design.md "Real-time core"): the velocity ramp (Jog), the
// lease that keeps it going (a jog whose lease runs out stops: a console that stops renewing it
// does not leave the machine moving) and the workspace boundary, short of which it stops by
// CoreSettings::jog_margin, whatever it is told. The homing's search is a jog the core renews
// itself. Core decides when a jog starts and what state it leaves. Real-time: no allocation,
// no lock.
#include "archi/model/machine.hpp"
#include "archi/trajectory/jog.hpp"

namespace archi {

class JogMotion {
 public:
  /// `machine` is kept by reference: it outlives the jog.
  JogMotion(const JogLimits& limits, const Machine& machine, const Pose& margin);

  /// A jog starts at rest at `from` (where the machine holds), off the boundary.
  void start(const Pose& from);
  /// Velocity `v` (zero: stop) until core time `lease_end` (s). A new velocity may leave the
  /// boundary: it is checked again on the next step. Real-time.
  void command(const PoseRate& v, double lease_end);
  /// The lease runs on to `lease_end` (s), the velocity unchanged. Real-time.
  void renew(double lease_end) { lease_end_ = lease_end; }
  /// Decelerate to rest. Real-time.
  void stop() { jog_.stop(); }

  /// The setpoint `dt` s on, at core time `now` (s): stopping once the lease has ended, or if
  /// one more step would let it come to rest within the margin of the workspace boundary
  /// (`reached_boundary`: just now, not on an earlier tick). Real-time.
  Setpoint advance(double dt, double now, bool& reached_boundary);

  const Jog& jog() const { return jog_; }
  bool at_rest() const { return jog_.at_rest(); }
  /// Stopped at the workspace boundary, since the last start or new velocity.
  bool at_boundary() const { return at_boundary_; }

 private:
  const Machine& machine_;
  Pose margin_;
  Jog jog_;
  double lease_end_ = 0.0;  ///< s, core time
  bool at_boundary_ = false;
};

}  // namespace archi
