#include "archi/motion/plan_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "archi/distribution/force_distribution.hpp"
#include "archi/model/dynamics.hpp"
#include "archi/model/jacobian.hpp"
#include "archi/model/workspace.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

constexpr double kJoinTolerance = 1e-6;  // m and rad: where one segment ends the next starts
// m/s and rad/s: the velocity one segment ends with and the next starts with (a jump would be
// an impulse of force); a motion starts and ends at rest within it.
constexpr double kJoinSpeedTolerance = 1e-4;

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

double round_up_ms(double seconds) { return std::ceil(seconds * 1e3) / 1e3; }

// The segment rebuilt through its constructor, which says what is wrong with it.
std::string segment_problem(const Segment& s) {
  if (!std::isfinite(s.theta.bend_in) || !std::isfinite(s.theta.bend_out))
    return "its θ law has a NaN or infinite bend; send finite bends (0 for θ linear in s)";
  try {
    if (s.kind == SegmentKind::arc)
      arc_segment(s.start, s.end, s.center, s.direction, s.duration, s.profile);
    else if (s.kind == SegmentKind::line)
      line_segment(s.start, s.end, s.duration, s.profile);
    else
      return "unknown segment kind";
  } catch (const PathError& e) {
    return e.what();
  }
  return {};
}

/// What is wrong with the velocity at the start of motion[n] (and at the end of the last
/// segment), empty when nothing: it must continue the previous segment's, and the motion
/// starts (unless checked from `start_time` > 0) and ends at rest (unless `open_end`).
std::string velocity_jump(std::span<const Segment> motion, int n, double start_time, bool open_end,
                          int first_number) {
  const Segment& seg = motion[n];
  const PoseRate in = sample(seg, 0.0).velocity;
  const PoseRate before =
      n > 0 ? sample(motion[n - 1], motion[n - 1].duration).velocity : PoseRate::Zero();
  if ((n > 0 || start_time <= 0.0) && (in - before).cwiseAbs().maxCoeff() > kJoinSpeedTolerance) {
    return n == 0 ? "does not start at rest; a motion starts from a standstill"
                  : format(
                        "starts at %.4f m/s where segment %.0f ends at %.4f m/s; a continuous "
                        "path keeps its velocity at every join",
                        in.head<2>().norm(), static_cast<double>(first_number + n - 1),
                        before.head<2>().norm());
  }
  if (!open_end && n + 1 == static_cast<int>(motion.size()) &&
      sample(seg, seg.duration).velocity.cwiseAbs().maxCoeff() > kJoinSpeedTolerance)
    return "does not end at rest: the last segment of a motion ends at a standstill";
  return {};
}

/// Refused at motion[segment], which the reason numbers first_number + segment.
PlanVerdict refuse(PlanVerdict v, PlanRefusal code, int segment, int first_number, double t,
                   const Pose& x, const std::string& why) {
  v.ok = false;
  v.code = code;
  v.segment = segment;
  v.time = t;
  v.pose = x;
  v.reason = "segment " + std::to_string(first_number + segment) + format(", t = %.4f s", t) +
             ", at " + describe_pose(x) + ": " + why;
  return v;
}

}  // namespace

std::string describe_pose(const Pose& x) {
  return format("(%.1f mm, %.1f mm, %.2f°)", x.x() * 1e3, x.y() * 1e3, degrees(x.z()));
}

namespace {

// What the machine would do at one setpoint of the motion.
struct Prediction {
  WorkspaceCheck workspace;
  double speed = 0.0;  // max |q̇_i|
  int speed_drive = 0;
  double force = 0.0;  // max |F_i| under the strategy, friction included
  int force_drive = 0;
  // The same under the worst feed change at this point (f in [0, f_max], |ḟ| at the ramp).
  double ramp_force = 0.0;
  int ramp_drive = 0;
};

class Predictor {
 public:
  // `step`: the time between two samples; λ's rate bound is per control tick.
  Predictor(const Machine& machine, const ControlSettings& control, double step, double feed_limit)
      : machine_(machine),
        control_(control),
        distribution_(machine, control.continuity_slack,
                      control.lambda_rate * step / control.period),
        feed_limit_(feed_limit),
        ramp_rate_(control.feed_ramp_rate()) {}

  // In time order: the distribution keeps its continuity from one sample to the next.
  Prediction operator()(const Setpoint& sp) {
    Prediction p;
    p.workspace = check_workspace(machine_, sp.pose);
    if (!p.workspace.ok()) return p;
    const Jacobian jm = *jacobian(machine_.geometry, sp.pose);  // reachable: checked above
    const DriveVelocities qd = jm * sp.velocity;
    p.speed = feed_limit_ * qd.cwiseAbs().maxCoeff(&p.speed_drive);
    const Wrench wrench = *inverse_dynamics(machine_, sp.pose, sp.velocity, sp.acceleration);
    const DriveForces fric = friction(machine_.inertia, qd);
    // The controller's distribution: friction in, the minimum infinity norm over the sum.
    const Distribution d =
        distribution_.distribute(control_.strategy, sp.pose, jm, wrench, control_.preload, fric);
    p.force = d.forces.cwiseAbs().maxCoeff(&p.force_drive);
    prepare_ramp(sp, jm, qd);
    const Ramp ramp = ramp_at(feed_limit_);
    p.ramp_force = ramp.force;
    p.ramp_drive = ramp.drive;
    return p;
  }

  /// The worst feed-change force at the last setpoint predicted, for a feed up to `f_max`
  /// instead (the terms that do not depend on it are kept from that prediction).
  struct Ramp {
    double force = 0.0;
    int drive = 0;
  };
  Ramp ramp_at(double f_max) const;

  /// For a refusal only: the least peak force of any distribution at `sp` (friction
  /// included), at the programmed feed and under the worst feed change. Stateless.
  struct Least {
    double programmed = 0.0;
    double feed_change = 0.0;
  };
  Least least(const Setpoint& sp) const {
    Least out;
    const std::optional<Jacobian> jm = jacobian(machine_.geometry, sp.pose);
    if (!jm) return out;
    const DriveVelocities qd = *jm * sp.velocity;
    const FeedWrenches w = feed_wrenches(sp);
    const DriveForces full = friction(machine_.inertia, DriveVelocities(feed_limit_ * qd));
    out.programmed = least_peak(*jm, w.w1 + w.g, friction(machine_.inertia, qd));
    const double f2 = feed_limit_ * feed_limit_;
    for (const double s : {0.0, f2})
      for (const double rate : {-ramp_rate_, ramp_rate_}) {
        const Wrench wrench = s * w.w1 + rate * w.w2 + w.g;
        out.feed_change = std::max({out.feed_change, least_peak(*jm, wrench, DriveForces::Zero()),
                                    least_peak(*jm, wrench, full)});
      }
    return out;
  }

 private:
  // Every F with J_mᵀ (F − friction) = F_nac is F̄ + friction + λ·k: the best over λ.
  static double least_peak(const Jacobian& jm, const Wrench& wrench, const DriveForces& fric) {
    const DriveForces base = ForceDistribution::min_euclidean(jm, wrench) + fric;
    const DriveVector k = null_vector(jm);
    return (base + ForceDistribution::min_infinity_lambda(base, k, 0.0, 0.0) * k)
        .cwiseAbs()
        .maxCoeff();
  }

  // The nacelle wrench at `sp` as a function of the feed: W = f²·W₁ + ḟ·W₂ + G, with
  // W₁ = M x'' + h(x, x') the programmed wrench without gravity and W₂ = M x' (see ramp_at).
  struct FeedWrenches {
    Wrench g = Wrench::Zero(), w1 = Wrench::Zero(), w2 = Wrench::Zero();
  };
  FeedWrenches feed_wrenches(const Setpoint& sp) const {
    const PoseRate zero = PoseRate::Zero();
    FeedWrenches w;
    w.g = *inverse_dynamics(machine_, sp.pose, zero, zero);
    w.w1 = *inverse_dynamics(machine_, sp.pose, sp.velocity, sp.acceleration) - w.g;
    w.w2 = *inverse_dynamics(machine_, sp.pose, zero, sp.velocity) - w.g;
    return w;
  }

  // The terms of the feed-change bound at `sp` that do not depend on f_max (ramp_at).
  void prepare_ramp(const Setpoint& sp, const Jacobian& jm, const DriveVelocities& qd) {
    RampTerms& r = ramp_;
    r.pose = sp.pose;
    r.qd = qd;
    const FeedWrenches w = feed_wrenches(sp);
    r.g = w.g;
    r.w1 = w.w1;
    r.w2 = w.w2;
    r.k = null_vector(jm);
    // F̄ is linear in the wrench: three minimum-norm solutions serve every corner.
    r.fbar1 = ForceDistribution::min_euclidean(jm, r.w1);
    r.fbar2 = ForceDistribution::min_euclidean(jm, r.w2);
    r.fbarg = ForceDistribution::min_euclidean(jm, r.g);
  }

  // What ramp_at needs of one setpoint, whatever f_max.
  struct RampTerms {
    Pose pose = Pose::Zero();
    DriveVelocities qd = DriveVelocities::Zero();
    Wrench g = Wrench::Zero(), w1 = Wrench::Zero(), w2 = Wrench::Zero();
    DriveVector k = DriveVector::Zero();
    DriveForces fbar1 = DriveForces::Zero(), fbar2 = DriveForces::Zero(),
                fbarg = DriveForces::Zero();
  };

  const Machine& machine_;
  const ControlSettings& control_;
  ForceDistribution distribution_;
  double feed_limit_;  // f_max
  double ramp_rate_;   // |ḟ| at the feed ramp (1/s)
  RampTerms ramp_;     // of the last setpoint predicted
};

// The corners of f² ∈ {0, f_max²}, ḟ = ±rate, and each drive's friction at rest or at full
// feed: W = f²·W₁ + ḟ·W₂ + G with W₁ = M x'' + h(x, x') the programmed wrench without
// gravity and W₂ = M x'. Taking f² and f (through the friction) as independent only widens
// the box. Each bound below is convex in (f², ḟ) and monotone in each drive's friction, so
// its largest value is at a corner:
// - two-arm and Euclidean: F_i = (linear map of W)_i + friction_i, drive by drive;
// - minimum infinity norm: the core minimises the peak of what it commands, W's
//   distribution plus friction, ‖F*(W, fric)‖∞ = min_λ ‖F̄(W) + fric + λk‖∞, and keeps λ
//   within the continuity slack of that optimum. Taking λ = λ*(W, 0) shows
//   ‖F*(W, fric)‖∞ ≤ ‖F*(W, 0) + fric‖∞ ≤ ‖F*(W, 0)‖∞ + max_i |friction_i|, so
//   max_i |F_i| ≤ ‖F*(W, 0)‖∞ + slack + max_i |friction_i|: still an upper bound of what
//   is commanded (safe, not tight), and convex in W since ‖F*(W, 0)‖∞ is.
// A larger f_max widens the box, so the bound never decreases with it.
Predictor::Ramp Predictor::ramp_at(double f_max) const {
  const RampTerms& r = ramp_;
  const DriveForces full = friction(machine_.inertia, DriveVelocities(f_max * r.qd));
  const double f2 = f_max * f_max;
  Ramp worst;
  auto consider = [&](double peak, int drive) {
    if (peak > worst.force) {
      worst.force = peak;
      worst.drive = drive;
    }
  };
  for (const double s : {0.0, f2})
    for (const double rate : {-ramp_rate_, ramp_rate_}) {
      const Wrench w = s * r.w1 + rate * r.w2 + r.g;
      const DriveForces fbar = s * r.fbar1 + rate * r.fbar2 + r.fbarg;
      int drive = 0;
      switch (control_.strategy) {
        case Strategy::min_infinity: {
          const DriveForces optimum =
              fbar + ForceDistribution::min_infinity_lambda(fbar, r.k, 0.0, 0.0) * r.k;
          (optimum + full).cwiseAbs().maxCoeff(&drive);  // the drive to name
          consider(optimum.cwiseAbs().maxCoeff() + control_.continuity_slack +
                       full.cwiseAbs().maxCoeff(),
                   drive);
          break;
        }
        case Strategy::min_euclidean:
        case Strategy::two_arm: {
          const DriveForces base =
              control_.strategy == Strategy::min_euclidean
                  ? fbar
                  : ForceDistribution::two_arm(machine_.geometry, r.pose, w, control_.preload);
          for (const DriveForces& fric : {DriveForces(DriveForces::Zero()), full}) {
            const double peak = (base + fric).cwiseAbs().maxCoeff(&drive);
            consider(peak, drive);
          }
          break;
        }
      }
    }
  return worst;
}

}  // namespace

PlanVerdict check_plan(const Machine& machine, const ControlSettings& control,
                       std::span<const Segment> motion, const PlanCheckOptions& options) {
  const double step = options.time_step > 0.0 ? std::min(options.time_step, 0.001) : 0.0005;
  const Limits& lim = machine.limits;
  const double feed_limit = std::clamp(options.feed_limit, 1.0, kMaxFeedOverride);
  Predictor predict(machine, control, step, feed_limit);
  PlanVerdict v;
  // The highest feed on the grid feed_limit + n·kFeedLimitStep, up to options.highest_feed,
  // that every sample so far passes: lowered a step at a time where a higher one fails.
  const double steps = std::floor(
      (std::min(options.highest_feed, kMaxFeedOverride) - feed_limit) / kFeedLimitStep + 1e-9);
  double granted = feed_limit + std::max(0.0, steps) * kFeedLimitStep;
  double t0 = 0.0;
  constexpr int kCancelEvery = 256;  // samples between two questions to options.cancelled
  int until_cancel_check = 0;
  std::string cancel_reason;
  for (int n = 0; n < static_cast<int>(motion.size()); ++n) {
    const Segment& seg = motion[n];
    if (const std::string problem = segment_problem(seg); !problem.empty())
      return refuse(v, PlanRefusal::invalid_segment, n, options.first_number, t0, seg.start,
                    problem);
    if (n > 0 && (seg.start - motion[n - 1].end).cwiseAbs().maxCoeff() > kJoinTolerance)
      return refuse(v, PlanRefusal::discontinuous, n, options.first_number, t0, seg.start,
                    "does not start where segment " + std::to_string(options.first_number + n - 1) +
                        " ends, " + describe_pose(motion[n - 1].end) + "; join them");
    if (const std::string jump =
            velocity_jump(motion, n, options.start_time, options.open_end, options.first_number);
        !jump.empty())
      return refuse(v, PlanRefusal::discontinuous, n, options.first_number, t0, seg.start, jump);
    // The first segment from options.start_time: what ran before it is not checked again.
    const double from = n == 0 ? std::clamp(options.start_time, 0.0, seg.duration) : 0.0;
    const int samples = static_cast<int>(std::ceil((seg.duration - from) / step - 1e-9));
    auto time_of = [&](int i) { return std::min(from + i * step, seg.duration); };
    auto at = [&](int i) { return sample(seg, time_of(i)); };
    for (int i = 0; i <= samples; ++i) {
      const double t = time_of(i);
      const Setpoint sp = at(i);
      if (options.cancelled && --until_cancel_check <= 0) {
        until_cancel_check = kCancelEvery;
        if (options.cancelled(cancel_reason))
          return refuse(v, PlanRefusal::cancelled, n, options.first_number, t0 + t, sp.pose,
                        cancel_reason);
      }
      const Prediction p = predict(sp);
      if (!p.workspace.ok())
        return refuse(v, PlanRefusal::workspace, n, options.first_number, t0 + t, sp.pose,
                      p.workspace.describe());
      v.peak_drive_speed = std::max(v.peak_drive_speed, p.speed);
      v.peak_drive_force = std::max(v.peak_drive_force, p.force);
      v.peak_ramp_force = std::max(v.peak_ramp_force, p.ramp_force);
      if (p.speed <= lim.drive_speed && p.force <= lim.drive_force &&
          p.ramp_force <= lim.drive_force) {
        while (granted > feed_limit && (p.speed * granted / feed_limit > lim.drive_speed ||
                                        predict.ramp_at(granted).force > lim.drive_force))
          granted = std::max(feed_limit, granted - kFeedLimitStep);
        continue;
      }

      // Refused here. The rest of the segment says how much longer it must take: speeds
      // scale as 1/T along the same path, inertial forces as 1/T².
      const Predictor::Least here = predict.least(sp);
      double peak_speed = p.speed, peak_force = p.force, peak_best = here.programmed;
      double peak_ramp = p.ramp_force, peak_ramp_best = here.feed_change;
      for (int j = i + 1; j <= samples; ++j) {
        const Setpoint later_sp = at(j);
        const Prediction later = predict(later_sp);
        if (!later.workspace.ok()) continue;
        const Predictor::Least least_later = predict.least(later_sp);
        peak_speed = std::max(peak_speed, later.speed);
        peak_force = std::max(peak_force, later.force);
        peak_best = std::max(peak_best, least_later.programmed);
        peak_ramp = std::max(peak_ramp, later.ramp_force);
        peak_ramp_best = std::max(peak_ramp_best, least_later.feed_change);
      }
      if (p.speed > lim.drive_speed) {
        v.drive = p.speed_drive;
        v.demand = p.speed;
        return refuse(v, PlanRefusal::drive_speed, n, options.first_number, t0 + t, sp.pose,
                      format("drive %.0f would move at %.3f m/s (limit %.3f m/s); make this "
                             "segment last at least %.3f s",
                             p.speed_drive + 1.0, p.speed, lim.drive_speed,
                             round_up_ms(seg.duration * peak_speed / lim.drive_speed)));
      }
      if (p.force <= lim.drive_force) {
        v.drive = p.ramp_drive;
        v.demand = p.ramp_force;
        v.under_feed_change = true;
        // Fine at the programmed feed, too much if the feed changes here. Inertial forces
        // scale as 1/T² and the ramp's as 1/T: stretching by the force ratio covers both.
        std::string why = format(
            "drive %.0f would need %.1f N (limit %.0f N) if the feed changed here (a pause, a "
            "feed override change or a controlled stop ramps it over %.3f s)",
            p.ramp_drive + 1.0, p.ramp_force, lim.drive_force, control.feed_ramp_time);
        if (peak_ramp_best > lim.drive_force)
          why +=
              format("; no strategy can stop this motion within its force limit (at least %.0f N)",
                     peak_ramp_best);
        else if (control.strategy != Strategy::min_infinity)
          why += format(
              "; the infinity strategy would need at least %.0f N (its optimum, friction included)",
              peak_ramp_best);
        why += format("; make this segment last about %.3f s",
                      round_up_ms(seg.duration * peak_ramp / lim.drive_force));
        return refuse(v, PlanRefusal::drive_force, n, options.first_number, t0 + t, sp.pose, why);
      }
      v.drive = p.force_drive;
      v.demand = p.force;
      std::string why = format("drive %.0f would need %.1f N (limit %.0f N) under this strategy",
                               p.force_drive + 1.0, p.force, lim.drive_force);
      if (peak_best > lim.drive_force)
        why += format(
            "; no strategy can produce this motion in this time (the least peak "
            "force of any distribution is %.0f N)",
            peak_best);
      else if (control.strategy != Strategy::min_infinity)
        why += format("; the infinity strategy would need %.0f N (its optimum, friction included)",
                      peak_best);
      why += format("; make this segment last about %.3f s",
                    round_up_ms(seg.duration * std::max(std::sqrt(peak_force / lim.drive_force),
                                                        peak_ramp / lim.drive_force)));
      return refuse(v, PlanRefusal::drive_force, n, options.first_number, t0 + t, sp.pose, why);
    }
    t0 += seg.duration;
  }
  v.feed_limit = granted;
  return v;
}

PlanVerdict check_plan(const Machine& machine, const ControlSettings& control,
                       const Segment& segment, const PlanCheckOptions& options) {
  return check_plan(machine, control, std::span<const Segment>(&segment, 1), options);
}

}  // namespace archi
