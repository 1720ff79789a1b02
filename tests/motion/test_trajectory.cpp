// Time laws, segments and the jog against finite differences and geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "archi/trajectory/jog.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/profile.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

constexpr Profile kProfiles[] = {Profile::sine_ramp, Profile::quintic};

TEST(Profile, StartsAndEndsAtRest) {
  for (Profile p : kProfiles) {
    const ProfilePoint a = evaluate(p, 0.0), b = evaluate(p, 1.0);
    EXPECT_DOUBLE_EQ(a.s, 0.0);
    EXPECT_DOUBLE_EQ(b.s, 1.0);
    EXPECT_NEAR(a.ds, 0.0, 1e-15);
    EXPECT_NEAR(b.ds, 0.0, 1e-15);
    EXPECT_NEAR(a.dds, 0.0, 1e-12);
    EXPECT_NEAR(b.dds, 0.0, 1e-12);
    EXPECT_EQ(evaluate(p, -0.5).s, 0.0);  // clamped
    EXPECT_EQ(evaluate(p, 1.5).s, 1.0);
  }
}

TEST(Profile, DerivativesMatchFiniteDifferences) {
  const double h = 1e-6;
  for (Profile p : kProfiles) {
    for (double tau = 0.01; tau < 0.995; tau += 0.0137) {
      const ProfilePoint lo = evaluate(p, tau - h), mid = evaluate(p, tau),
                         hi = evaluate(p, tau + h);
      EXPECT_NEAR(mid.ds, (hi.s - lo.s) / (2 * h), 1e-7) << tau;
      EXPECT_NEAR(mid.dds, (hi.ds - lo.ds) / (2 * h), 1e-5) << tau;
    }
  }
}

TEST(Profile, SineRampCruisesAtOneAndAHalfOverTheMiddleThird) {
  for (double tau : {0.34, 0.4, 0.5, 0.6, 0.66}) {
    EXPECT_DOUBLE_EQ(evaluate(Profile::sine_ramp, tau).ds, 1.5);
    EXPECT_DOUBLE_EQ(evaluate(Profile::sine_ramp, tau).dds, 0.0);
  }
  EXPECT_NEAR(evaluate(Profile::sine_ramp, 0.5).s, 0.5, 1e-15);
  EXPECT_NEAR(evaluate(Profile::sine_ramp, 1.0 / 6.0).dds, peak_acceleration(Profile::sine_ramp),
              1e-12);
}

TEST(Profile, PeaksAreThoseSampled) {
  for (Profile p : kProfiles) {
    double rate = 0.0, acc = 0.0;
    for (double tau = 0.0; tau <= 1.0; tau += 1e-5) {
      rate = std::max(rate, evaluate(p, tau).ds);
      acc = std::max(acc, std::abs(evaluate(p, tau).dds));
    }
    EXPECT_NEAR(rate, peak_rate(p), 1e-6);
    EXPECT_NEAR(acc, peak_acceleration(p), 1e-6);
  }
}

// Velocity and acceleration of a segment by central differences of its poses and velocities.
void expect_consistent(const Segment& seg) {
  const double h = 1e-6;
  for (double t = h; t < seg.duration - h; t += seg.duration / 97.0) {
    const Setpoint lo = sample(seg, t - h), mid = sample(seg, t), hi = sample(seg, t + h);
    EXPECT_LT((mid.velocity - (hi.pose - lo.pose) / (2 * h)).cwiseAbs().maxCoeff(), 1e-6) << t;
    EXPECT_LT((mid.acceleration - (hi.velocity - lo.velocity) / (2 * h)).cwiseAbs().maxCoeff(),
              1e-4)
        << t;
  }
}

TEST(Sample, LineGoesStraightFromStartToEnd) {
  const Pose a(0.95, -0.5, kPi / 2), b(1.35, -0.65, 0.0);
  for (Profile p : kProfiles) {
    const Segment seg = line_segment(a, b, 0.4, p);
    EXPECT_EQ(sample(seg, 0.0).pose, a);
    EXPECT_EQ(sample(seg, 0.4).pose, b);
    EXPECT_EQ(sample(seg, -1.0).pose, a);
    EXPECT_EQ(sample(seg, 9.0).pose, b);
    EXPECT_EQ(sample(seg, 9.0).velocity, PoseRate::Zero());
    const Eigen::Vector2d dir = (b - a).head<2>().normalized();
    for (double t = 0.0; t <= 0.4; t += 0.01) {
      const Eigen::Vector2d off = sample(seg, t).pose.head<2>() - a.head<2>();
      EXPECT_NEAR(off.x() * dir.y() - off.y() * dir.x(), 0.0, 1e-15);
    }
    // θ follows the same law as the path: halfway along at half time (symmetric laws).
    EXPECT_NEAR(sample(seg, 0.2).pose.z(), kPi / 4, 1e-12);
    expect_consistent(seg);
  }
}

TEST(Sample, ArcStaysOnItsCircle) {
  const Eigen::Vector2d c(1.15, -0.55);
  const Pose a(1.25, -0.55, 0.0), b(1.15, -0.45, kPi);
  for (int dir : {1, -1}) {
    const Segment seg = arc_segment(a, b, c, dir, 0.5, Profile::quintic);
    for (double t = 0.0; t <= 0.5; t += 0.005)
      EXPECT_NEAR((sample(seg, t).pose.head<2>() - c).norm(), 0.1, 1e-12);
    EXPECT_LT((sample(seg, 0.5).pose - b).norm(), 1e-15);
    expect_consistent(seg);
  }
  // A quarter counter-clockwise passes 45°; clockwise goes the long way, through −135°.
  const Segment ccw = arc_segment(a, b, c, 1, 0.5), cw = arc_segment(a, b, c, -1, 0.5);
  EXPECT_NEAR(arc_sweep(ccw), kPi / 2, 1e-12);
  EXPECT_NEAR(arc_sweep(cw), -1.5 * kPi, 1e-12);
  const Eigen::Vector2d m_ccw = sample(ccw, 0.25).pose.head<2>() - c,
                        m_cw = sample(cw, 0.25).pose.head<2>() - c;
  EXPECT_NEAR(std::atan2(m_ccw.y(), m_ccw.x()), kPi / 4, 1e-9);
  EXPECT_NEAR(std::atan2(m_cw.y(), m_cw.x()), -0.75 * kPi, 1e-9);
}

TEST(Sample, ArcBackToItsStartIsAFullCircle) {
  const Eigen::Vector2d c(1.15, -0.55);
  const Pose a(1.25, -0.55, 0.0);
  const Segment seg = arc_segment(a, a, c, -1, 1.0);
  EXPECT_NEAR(arc_sweep(seg), -2 * kPi, 1e-12);
  EXPECT_NEAR(path_length(seg), 0.2 * kPi, 1e-12);
  EXPECT_NEAR((sample(seg, 0.5).pose.head<2>() - Eigen::Vector2d(1.05, -0.55)).norm(), 0.0, 1e-12);
}

/// θ of a cubic Hermite law in the textbook basis, written here from its definition (not the
/// sampler's form): θ = h₀₀ θ₀ + h₀₁ θ₁ + h₁₀ m₀ + h₁₁ m₁ with m the slopes dθ/ds.
double hermite_theta(double theta0, double theta1, double m0, double m1, double s) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * theta0 + (-2 * s3 + 3 * s2) * theta1 + (s3 - 2 * s2 + s) * m0 +
         (s3 - s2) * m1;
}

/// A segment (a line, or a quarter circle R50 mm) whose θ turns from 0.2 to −0.4 rad with
/// slopes 1.5 and −2.5 rad at its ends.
Segment bent(SegmentKind kind, Profile profile) {
  const Pose a(1.20, -0.55, 0.2), b(1.15, -0.50, -0.4);
  Segment seg = kind == SegmentKind::arc
                    ? arc_segment(a, b, Eigen::Vector2d(1.15, -0.55), 1, 0.3, profile)
                    : line_segment(a, b, 0.3, profile);
  const double delta = b.z() - a.z();
  seg.theta = {1.5 - delta, -2.5 - delta};
  if (profile == Profile::path) seg.law = {0.4, -0.3, 0.7, 0.2};
  return seg;
}

TEST(ThetaLaw, WithoutABendThetaIsExactlyLinearInThePath) {
  const Segment seg = line_segment(Pose(1.1, -0.5, 0.3), Pose(1.2, -0.6, -1.7), 0.5);
  for (double t = 0.0; t <= 0.5; t += 0.01) {
    const ProfilePoint law = evaluate(seg.profile, t / 0.5);
    const double s = law.s;
    const Setpoint sp = sample(seg, t);
    if (s < 1.0) {  // at s = 1 the sampler lands on the programmed end
      EXPECT_EQ(sp.pose.z(), 0.3 + s * (-1.7 - 0.3)) << t;
    }
    EXPECT_EQ(sp.velocity.z(), (-1.7 - 0.3) * (law.ds / 0.5)) << t;
    EXPECT_EQ(sp.acceleration.z(), (-1.7 - 0.3) * (law.dds / 0.25)) << t;
    EXPECT_EQ(derivatives_along(seg, s).second.z(), 0.0);
  }
  EXPECT_EQ(theta_slope_bound(seg), 2.0);
  EXPECT_EQ(theta_bend_bound(seg), 0.0);
}

TEST(ThetaLaw, ABentThetaIsTheHermiteCubicAndItsRatesThoseOfTheSampledTheta) {
  for (const SegmentKind kind : {SegmentKind::line, SegmentKind::arc}) {
    for (const Profile profile : {Profile::sine_ramp, Profile::quintic, Profile::path}) {
      const Segment seg = bent(kind, profile);
      const std::string what = std::string(kind == SegmentKind::arc ? "arc" : "line") +
                               ", profile " + std::to_string(static_cast<int>(profile));
      // θ(s) against the textbook basis, its slopes at the ends as given.
      for (double s = 0.0; s <= 1.0; s += 0.05)
        EXPECT_NEAR(pose_along(seg, s).z(), hermite_theta(0.2, -0.4, 1.5, -2.5, s), 1e-14) << what;
      EXPECT_NEAR(derivatives_along(seg, 0.0).first.z(), 1.5, 1e-14) << what;
      EXPECT_NEAR(derivatives_along(seg, 1.0).first.z(), -2.5, 1e-14) << what;
      EXPECT_EQ(sample(seg, 0.0).pose.z(), 0.2) << what;
      EXPECT_NEAR(sample(seg, seg.duration).pose.z(), -0.4, 1e-12) << what;
      // θ̇ and θ̈ against central differences of the sampled θ and θ̇ (between the sine
      // ramp's thirds, where its acceleration steps).
      constexpr double h = 1e-6;
      for (double t = 0.005; t < seg.duration - 0.005; t += 0.01) {
        const Setpoint sp = sample(seg, t), before = sample(seg, t - h), after = sample(seg, t + h);
        EXPECT_NEAR(sp.velocity.z(), (after.pose.z() - before.pose.z()) / (2 * h), 1e-6)
            << what << ", t " << t;
        EXPECT_NEAR(sp.acceleration.z(), (after.velocity.z() - before.velocity.z()) / (2 * h), 1e-4)
            << what << ", t " << t;
        EXPECT_NEAR(sp.acceleration.z(),
                    (after.pose.z() - 2 * sp.pose.z() + before.pose.z()) / (h * h), 2e-1)
            << what << ", t " << t;
      }
    }
  }
}

TEST(ThetaLaw, ItsBoundsAreTheLargestSampledSlopeAndBend) {
  // θ from 0.2 to −0.4 rad: the largest slope at an end, inside (both slopes 0: −0.9 rad at
  // s = ½), or everywhere (no bend).
  for (const auto& [in, out] :
       {std::pair{1.5, -2.5}, {0.0, 3.0}, {0.0, 0.0}, {0.5, -0.2}, {-0.6, -0.6}, {2.0, 2.0}}) {
    Segment seg = bent(SegmentKind::line, Profile::quintic);
    const double delta = seg.end.z() - seg.start.z();
    seg.theta = {in - delta, out - delta};
    double slope = 0.0, bend = 0.0;
    for (int i = 0; i <= 100000; ++i) {
      const PathDerivatives d = derivatives_along(seg, i / 100000.0);
      slope = std::max(slope, std::abs(d.first.z()));
      bend = std::max(bend, std::abs(d.second.z()));
    }
    EXPECT_NEAR(theta_slope_bound(seg), slope, 1e-9) << in << ", " << out;
    EXPECT_NEAR(theta_bend_bound(seg), bend, 1e-12) << in << ", " << out;
  }
}

TEST(Path, RefusesBadSegmentsAndSaysWhy) {
  const Pose a(1.0, -0.5, 0.0), b(1.2, -0.5, 0.0);
  const Eigen::Vector2d c(1.1, -0.5);
  auto message = [](auto&& build) {
    try {
      build();
    } catch (const PathError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { line_segment(a, b, 0.0); }).find("positive"), std::string::npos);
  EXPECT_NE(message([&] { line_segment(a, b, -1.0); }).find("positive"), std::string::npos);
  EXPECT_NE(message([&] { line_segment(a, b, std::nan("")); }).find("positive"), std::string::npos);
  EXPECT_NE(message([&] { line_segment(Pose(std::nan(""), 0, 0), b, 1.0); }).find("start"),
            std::string::npos);
  EXPECT_NE(message([&] { line_segment(a, Pose(0, INFINITY, 0), 1.0); }).find("end"),
            std::string::npos);
  EXPECT_NE(message([&] { arc_segment(a, Pose(1.2, -0.49, 0), c, 1, 1.0); }).find("radii differ"),
            std::string::npos);
  EXPECT_NE(message([&] { arc_segment(a, b, a.head<2>(), 1, 1.0); }).find("radius is zero"),
            std::string::npos);
  EXPECT_NE(message([&] { arc_segment(a, b, c, 2, 1.0); }).find("direction"), std::string::npos);
  // Within the tolerance, an arc is accepted.
  EXPECT_NO_THROW(arc_segment(a, Pose(1.2, -0.5 + 1e-6, 0), c, 1, 1.0));
}

TEST(Path, DurationForSpeedGivesThatPeakSpeed) {
  const Pose a(0.95, -0.5, kPi / 2), b(1.35, -0.65, 0.0);
  for (Profile p : kProfiles) {
    const double t = duration_for_speed(line_segment(a, b, 1.0, p), 1.2);
    const Segment seg = line_segment(a, b, t, p);
    double peak = 0.0;
    for (double s = 0.0; s <= t; s += t / 4000)
      peak = std::max(peak, sample(seg, s).velocity.head<2>().norm());
    EXPECT_NEAR(peak, 1.2, 1e-4);
    // With a tight angular limit, the turn sets the duration instead.
    const double slow = duration_for_speed(seg, 1.2, 1.0);
    double omega = 0.0;
    const Segment turn = line_segment(a, b, slow, p);
    for (double s = 0.0; s <= slow; s += slow / 4000)
      omega = std::max(omega, std::abs(sample(turn, s).velocity.z()));
    EXPECT_NEAR(omega, 1.0, 1e-4);
  }
  const Segment circle = arc_segment(Pose(1.25, -0.55, 0), Pose(1.25, -0.55, 2 * kPi),
                                     Eigen::Vector2d(1.15, -0.55), 1, 1.0, Profile::quintic);
  EXPECT_NEAR(duration_for_speed(circle, 0.5), 1.875 * 0.2 * kPi / 0.5, 1e-12);
  EXPECT_THROW(duration_for_speed(circle, 0.0), PathError);
  EXPECT_EQ(duration_for_speed(line_segment(a, a, 1.0), 1.0), 0.0);
}

TEST(Jog, RampsAtTheAccelerationLimitAndHoldsTheCommand) {
  Jog jog;
  const JogLimits& lim = jog.limits();
  const Pose start(1.15, -0.55, 0.0);
  jog.reset(start);
  ASSERT_TRUE(jog.command(PoseRate(0.1, 0.0, 0.0)));
  const double dt = 0.0005;
  for (int i = 1; i <= 200; ++i) {
    const Setpoint& s = jog.step(dt);
    EXPECT_NEAR(s.velocity.x(), std::min(0.1, lim.max_acceleration.x() * dt * i), 1e-12);
  }
  // 0.05 s of ramp to 0.1 m/s (2.5 mm), then 0.05 s at 0.1 m/s (5 mm).
  EXPECT_NEAR(jog.setpoint().pose.x() - start.x(), 0.5 * 0.1 * 0.05 + 0.1 * 0.05, 1e-12);
  EXPECT_EQ(jog.setpoint().pose.y(), start.y());
  EXPECT_FALSE(jog.at_rest());
}

TEST(Jog, StopsAtTheLimitWhereItSaidItWould) {
  Jog jog;
  jog.reset(Pose(1.15, -0.55, 0.0));
  jog.command(PoseRate(0.2, -0.15, 1.0));
  for (int i = 0; i < 400; ++i) jog.step(0.0005);
  const Pose predicted = jog.stopping_pose();
  jog.stop();
  int ticks = 0;
  while (!jog.at_rest() && ticks < 10000) {
    const Setpoint& s = jog.step(0.0005);
    ++ticks;
    EXPECT_LE(std::abs(s.acceleration.x()), jog.limits().max_acceleration.x() + 1e-12);
  }
  EXPECT_TRUE(jog.at_rest());
  EXPECT_NEAR(ticks * 0.0005, 0.2 / jog.limits().max_acceleration.x(), 0.001);  // x stops last
  const double a = jog.limits().max_acceleration.x(), dt = 0.0005;
  EXPECT_LT((jog.setpoint().pose - predicted).cwiseAbs().maxCoeff(), a * dt * dt);
}

TEST(Jog, ClampsToTheSpeedLimitAndRefusesNonsense) {
  Jog jog;
  jog.reset(Pose::Zero());
  ASSERT_TRUE(jog.command(PoseRate(10.0, -10.0, 100.0)));
  EXPECT_EQ(jog.commanded(), PoseRate(jog.limits().max_velocity.x(), -jog.limits().max_velocity.y(),
                                      jog.limits().max_velocity.z()));
  EXPECT_FALSE(jog.command(PoseRate(std::nan(""), 0, 0)));
  EXPECT_EQ(jog.commanded().x(), jog.limits().max_velocity.x());  // unchanged
  JogLimits bad;
  bad.max_acceleration.z() = 0.0;
  EXPECT_THROW(Jog{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace archi
