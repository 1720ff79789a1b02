// Corners of a continuous path (G64) where a line meets an arc or two arcs meet, against
// independent references: the setpoint's distance from the programmed pieces by brute force
// (to the programmed line or circle, computed here from the pieces' definitions), the velocity
// on both sides of every join, the speed through the corner, and the core's plan check for
// the default machine. Each test prints what it measured ("[measured] ...").
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <numeric>
#include <sstream>
#include <vector>

#include "archi/config/machine_config.hpp"
#include "archi/motion/plan_check.hpp"
#include "archi/program/continuous_path.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/trajectory/path.hpp"
#include "archi/trajectory/sample.hpp"

namespace archi {
namespace {

constexpr double kStep = 1.0e-4;  ///< s between the samples of a planned motion
const Eigen::Vector2d kCorner(1.15, -0.55);

Eigen::Vector2d rotated(const Eigen::Vector2d& v, double angle) {
  return {std::cos(angle) * v.x() - std::sin(angle) * v.y(),
          std::sin(angle) * v.x() + std::cos(angle) * v.y()};
}

/// A programmed piece as the test defines it: a line from `a` to `b`, or an arc about `c` of
/// radius `r` from angle `from` turning by `sweep` (signed).
struct Programmed {
  bool arc = false;
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double r = 0.0, from = 0.0, sweep = 0.0;
  double theta0 = 0.0, theta1 = 0.0;  ///< rad at its start and end

  double distance(const Eigen::Vector2d& q) const {
    if (!arc) {
      const Eigen::Vector2d d = b - a;
      const double u = std::clamp((q - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
      return (q - a - u * d).norm();
    }
    // Nearest of: the circle where q's angle is within the arc, and its two ends.
    const Eigen::Vector2d w = q - c;
    double at = std::atan2(w.y(), w.x()) - from;  // angle from the start, in the sweep's sense
    at = std::remainder(at, 2.0 * kPi);
    if (sweep < 0.0) at = -at;
    if (at < 0.0) at += 2.0 * kPi;
    const double ends = std::min((q - a).norm(), (q - b).norm());
    return at <= std::abs(sweep) ? std::min(ends, std::abs(w.norm() - r)) : ends;
  }

  Segment segment() const {
    const Pose s(a.x(), a.y(), theta0), e(b.x(), b.y(), theta1);
    return arc ? arc_segment(s, e, c, sweep > 0.0 ? 1 : -1, 1.0) : line_segment(s, e, 1.0);
  }
};

Programmed line_to(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  Programmed p;
  p.a = from;
  p.b = to;
  return p;
}

/// An arc of radius r leaving `start` along `direction`, turning `turn` (rad, signed: > 0
/// counter-clockwise) about its centre.
Programmed arc_from(const Eigen::Vector2d& start, const Eigen::Vector2d& direction, double r,
                    double turn) {
  Programmed p;
  p.arc = true;
  p.r = r;
  p.sweep = turn;
  const int side = turn > 0.0 ? 1 : -1;
  p.c = start + side * r * Eigen::Vector2d(-direction.y(), direction.x());
  p.from = std::atan2(start.y() - p.c.y(), start.x() - p.c.x());
  p.a = start;
  p.b = p.c + r * Eigen::Vector2d(std::cos(p.from + turn), std::sin(p.from + turn));
  return p;
}

/// The same arc ending at `end` along `direction`.
Programmed arc_to(const Eigen::Vector2d& end, const Eigen::Vector2d& direction, double r,
                  double turn) {
  Programmed reversed = arc_from(end, -direction, r, -turn);
  Programmed p = reversed;
  std::swap(p.a, p.b);
  p.from = reversed.from + reversed.sweep;
  p.sweep = turn;
  return p;
}

struct Measured {
  double deviation = 0.0;     ///< m: largest distance of a setpoint from the programmed pieces
  double jump = 0.0;          ///< m/s and rad/s: largest velocity difference across a join
  double corner_speed = 1e9;  ///< m/s: lowest speed within 1 mm of the corner
  double duration = 0.0;      ///< s
  double theta_low = 1e9, theta_high = -1e9;  ///< rad: the range θ passes
};

Measured measure(const std::vector<Segment>& plan, const std::vector<Programmed>& pieces,
                 const Eigen::Vector2d& corner) {
  Measured m;
  m.duration = motion_duration(plan);
  for (std::size_t k = 0; k < plan.size(); ++k) {
    if (k > 0) {
      const PoseRate before = sample(plan[k - 1], plan[k - 1].duration).velocity;
      const PoseRate after = sample(plan[k], 0.0).velocity;
      m.jump = std::max(m.jump, (before - after).cwiseAbs().maxCoeff());
    }
    const Segment& s = plan[k];
    for (double t = 0.0;; t = std::min(t + kStep, s.duration)) {
      const Setpoint sp = sample(s, t);
      double d = 1e9;
      for (const Programmed& p : pieces) d = std::min(d, p.distance(sp.pose.head<2>()));
      m.deviation = std::max(m.deviation, d);
      if ((sp.pose.head<2>() - corner).norm() < 1e-3)
        m.corner_speed = std::min(m.corner_speed, sp.velocity.head<2>().norm());
      m.theta_low = std::min(m.theta_low, sp.pose.z());
      m.theta_high = std::max(m.theta_high, sp.pose.z());
      if (t >= s.duration) break;
    }
  }
  return m;
}

std::vector<Segment> plan(const std::vector<Programmed>& pieces, double feed, double tolerance) {
  std::vector<PathMove> moves;
  for (const Programmed& p : pieces) moves.push_back({p.segment(), feed, tolerance});
  return plan_continuous_path(moves, PathSettings{});
}

/// Plans the corner, checks what every corner must meet and returns what it measured.
Measured corner(const std::vector<Programmed>& pieces, double tolerance, const char* what) {
  constexpr double feed = 0.05;  // m/s, F3000
  const std::vector<Segment> segments = plan(pieces, feed, tolerance);
  const Measured m = measure(segments, pieces, pieces.front().b);
  EXPECT_LE(m.deviation, tolerance + 1e-9) << what;
  EXPECT_GE(m.deviation, 0.3 * tolerance) << what << ": the corner uses its tolerance";
  EXPECT_LE(m.jump, 1e-5) << what << ": a tenth of what the core's plan check allows";
  EXPECT_GT(m.corner_speed, 0.05 * feed) << what << ": the corner is passed without stopping";
  const MachineConfig config;
  const PlanVerdict v = check_plan(config.machine, config.control, segments);
  EXPECT_TRUE(v.ok) << what << ": " << v.reason;
  std::cout << "[measured] " << what << ", P " << tolerance * 1e3 << " mm: deviation "
            << m.deviation * 1e3 << " mm, through the corner at " << m.corner_speed * 60000.0
            << " mm/min, largest jump " << m.jump << ", " << m.duration << " s\n";
  return m;
}

constexpr double kDegree = kPi / 180.0;

TEST(CornerBlend, LineIntoArcAtVariousAnglesAndRadiiStaysWithinP) {
  const Eigen::Vector2d d(1.0, 0.0);
  for (const double angle : {20.0, 60.0, 90.0, 135.0}) {
    for (const double r : {2e-3, 10e-3, 50e-3}) {
      for (const double bend : {1.0, -1.0}) {  // the arc bends with the corner or against it
        const Eigen::Vector2d out = rotated(d, angle * kDegree);
        const double sweep = bend * std::min(5e-3 / r, 150.0 * kDegree);
        const std::vector<Programmed> pieces{line_to(kCorner - 5e-3 * d, kCorner),
                                             arc_from(kCorner, out, r, sweep)};
        for (const double p : {0.01e-3, 0.05e-3}) {
          std::ostringstream what;
          what << "line into arc R" << r * 1e3 << " mm at " << angle << "°"
               << (bend > 0 ? " bending with the corner" : " bending against it");
          corner(pieces, p, what.str().c_str());
        }
      }
    }
  }
}

TEST(CornerBlend, ArcIntoLineAndArcIntoArcStayWithinP) {
  const Eigen::Vector2d d(1.0, 0.0);
  for (const double angle : {-30.0, 70.0, 120.0}) {
    for (const double r : {3e-3, 20e-3}) {
      const Eigen::Vector2d out = rotated(d, angle * kDegree);
      const double sweep = std::min(5e-3 / r, 120.0 * kDegree);
      const Programmed arc_in = arc_to(kCorner, d, r, sweep);
      std::ostringstream line_what, arc_what;
      line_what << "arc R" << r * 1e3 << " mm into line at " << angle << "°";
      corner({arc_in, line_to(kCorner, kCorner + 5e-3 * out)}, 0.02e-3, line_what.str().c_str());
      arc_what << "arc R" << r * 1e3 << " mm into arc R" << 2 * r * 1e3 << " mm at " << angle
               << "°";
      corner({arc_in, arc_from(kCorner, out, 2 * r, -sweep / 2)}, 0.02e-3, arc_what.str().c_str());
    }
  }
}

TEST(CornerBlend, ATangentLineIntoAnArcContinuesWithoutABlendOrASlowdown) {
  constexpr double feed = 0.05;
  const Eigen::Vector2d d(1.0, 0.0);
  const std::vector<Programmed> pieces{line_to(kCorner - 20e-3 * d, kCorner),
                                       arc_from(kCorner, d, 20e-3, kPi / 2)};
  const std::vector<Segment> segments = plan(pieces, feed, 0.02e-3);
  const Measured m = measure(segments, pieces, kCorner);
  for (const Segment& s : segments) {
    if (s.kind == SegmentKind::arc) {
      EXPECT_NEAR((s.start.head<2>() - s.center).norm(), 20e-3, 1e-9) << "no blend arc";
    }
  }
  EXPECT_LE(m.deviation, 1e-9);
  EXPECT_GE(m.corner_speed, 0.999 * feed) << "√(a R) = 0.14 m/s is above F: no slowdown";
  EXPECT_LE(m.jump, 1e-5);
  std::cout << "[measured] tangent line into arc R20 mm at F3000: through the join at "
            << m.corner_speed * 60000.0 << " mm/min, deviation " << m.deviation * 1e3 << " mm\n";
}

TEST(CornerBlend, AReversalStillStops) {
  const Eigen::Vector2d d(1.0, 0.0);
  for (const double angle : {170.0, 180.0}) {
    const Eigen::Vector2d out = rotated(d, angle * kDegree);
    const std::vector<Programmed> pieces{line_to(kCorner - 5e-3 * d, kCorner),
                                         arc_from(kCorner, out, 10e-3, 0.5)};
    const std::vector<Segment> segments = plan(pieces, 0.05, 0.05e-3);
    const Measured m = measure(segments, pieces, kCorner);
    EXPECT_LE(m.corner_speed, 1e-6) << angle << "°: at rest at the corner";
    EXPECT_LE(m.deviation, 1e-9) << angle << "°: not blended";
    const MachineConfig config;
    const PlanVerdict v = check_plan(config.machine, config.control, segments);
    EXPECT_TRUE(v.ok) << v.reason;
  }
}

TEST(CornerBlend, ArcsWhoseRadiiDifferAtTheirEndsStillJoinContinuously) {
  // A program's arc may end off its start's radius (I J rounded to the micrometre); the
  // sampler then moves the radius along the arc, and a blend must still meet it tangentially.
  const Eigen::Vector2d d(1.0, 0.0);
  for (const double off : {-1e-6, 1e-6}) {
    const Programmed in = arc_to(kCorner, d, 3e-3, 1.5);
    const Programmed out = arc_from(kCorner, rotated(d, 1.0), 3e-3, -1.5);
    std::vector<PathMove> moves{{in.segment(), 0.05, 0.02e-3}, {out.segment(), 0.05, 0.02e-3}};
    // The first arc starts off its radius, the second ends off it.
    Segment& first = moves[0].geometry;
    first.start.head<2>() += off * (first.start.head<2>() - first.center).normalized();
    Segment& second = moves[1].geometry;
    second.end.head<2>() += off * (second.end.head<2>() - second.center).normalized();
    const std::vector<Segment> segments = plan_continuous_path(moves, PathSettings{});
    const Measured m = measure(segments, {in, out}, kCorner);
    EXPECT_LE(m.jump, 1e-5) << off;
    EXPECT_LE(m.deviation, 0.02e-3 + std::abs(off)) << off;
    EXPECT_GT(m.corner_speed, 0.0) << off;
    const MachineConfig config;
    const PlanVerdict v = check_plan(config.machine, config.control, segments);
    EXPECT_TRUE(v.ok) << v.reason;
    std::cout << "[measured] arcs R3 mm " << off * 1e3 << " mm off their radius at the far ends: "
              << "largest velocity jump " << m.jump << " m/s, deviation " << m.deviation * 1e3
              << " mm\n";
  }
}

/// What θ does along a plan, measured from the sampled θ alone: the largest step of its rate
/// at a join (one-sided differences of θ over `h` just before and just after each join, less
/// what θ's acceleration moves the rate over h) and the largest |θ̈| (the sampler's).
struct ThetaMeasured {
  double rate_step = 0.0;     ///< rad/s
  double acceleration = 0.0;  ///< rad/s²
};

ThetaMeasured measure_theta(const std::vector<Segment>& plan) {
  constexpr double h = 1e-6;  ///< s
  ThetaMeasured m;
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const Segment& s = plan[k];
    for (double t = 0.0;; t = std::min(t + kStep, s.duration)) {
      m.acceleration = std::max(m.acceleration, std::abs(sample(s, t).acceleration.z()));
      if (t >= s.duration) break;
    }
    if (k == 0) continue;
    const Segment& p = plan[k - 1];
    const double before = (sample(p, p.duration).pose.z() - sample(p, p.duration - h).pose.z()) / h;
    const double after = (sample(s, h).pose.z() - sample(s, 0.0).pose.z()) / h;
    m.rate_step = std::max(m.rate_step, std::abs(after - before));
  }
  // A one-sided difference is the rate half a step inside: up to |θ̈| h / 2 off on each side.
  m.rate_step = std::max(0.0, m.rate_step - m.acceleration * h);
  return m;
}

/// The moves of `pieces` at `feed`, blended at their corners within `tolerance` (or, with
/// `stop`, coming to rest at each: the path before θ could blend), each corner passed as
/// `choice` says.
std::vector<Segment> plan_moves(const std::vector<Programmed>& pieces, double feed,
                                double tolerance, bool stop,
                                CornerChoice choice = CornerChoice::faster) {
  std::vector<PathMove> moves;
  for (const Programmed& p : pieces) moves.push_back({p.segment(), feed, stop ? 0.0 : tolerance});
  return plan_continuous_path(moves, PathSettings{}, choice);
}

TEST(CornerBlend, WhereThetaTurnsAcrossARealCornerItBlendsWithThePath) {
  // θ's own law in a segment lets a blend carry θ from the first move's dθ/dS to the
  // second's, so a corner where θ turns is blended like one where it does not, at the speed
  // the angular acceleration allows through the blend.
  constexpr double feed = 0.05, tolerance = 0.05e-3;  // F3000, P0.05
  const Eigen::Vector2d d(1.0, 0.0);
  struct Case {
    const char* what;
    std::vector<Programmed> pieces;
  };
  std::vector<Case> cases;
  // Lines of 20 mm; θ at the rates named.
  auto lines = [&](double angle_deg, double theta_corner, double theta_end) {
    std::vector<Programmed> p{line_to(kCorner - 20e-3 * d, kCorner),
                              line_to(kCorner, kCorner + 20e-3 * rotated(d, angle_deg * kDegree))};
    p[0].theta1 = p[1].theta0 = theta_corner;
    p[1].theta1 = theta_end;
    return p;
  };
  cases.push_back({"90° corner, θ at 10 then 50 rad/m", lines(90.0, 0.2, 1.2)});
  cases.push_back({"40° corner, θ at 10 rad/m on both", lines(40.0, 0.2, 0.4)});
  cases.push_back(
      {"40° corner, θ at 10 then -20 rad/m (C peaks at the corner)", lines(40.0, 0.2, -0.2)});
  std::vector<Programmed> arc{line_to(kCorner - 5e-3 * d, kCorner),
                              arc_from(kCorner, rotated(d, 1.0), 10e-3, 0.5)};
  arc[0].theta1 = arc[1].theta0 = 0.1;
  arc[1].theta1 = 0.3;
  cases.push_back({"line into an arc R10 mm at 57°, θ at 20 then 40 rad/m", arc});
  const PathSettings settings;
  const MachineConfig config;
  for (const Case& c : cases) {
    // The blend itself, even where stopping would be faster (CornerBlend.
    // EachCornerIsBlendedOrStoppedAtWhicheverIsFaster).
    const std::vector<Segment> blended =
        plan_moves(c.pieces, feed, tolerance, false, CornerChoice::blend);
    // For comparison only: where θ's own acceleration sets the pace (its rate reversing, or
    // changing fivefold) stopping can be faster.
    const std::vector<Segment> stopped = plan_moves(c.pieces, feed, tolerance, true);
    const Measured m = measure(blended, c.pieces, kCorner);
    const ThetaMeasured theta = measure_theta(blended);
    const auto [lo, hi] = std::minmax({c.pieces[0].theta0, c.pieces[0].theta1, c.pieces[1].theta1});
    EXPECT_GT(m.corner_speed, 0.05 * feed) << c.what << ": through the corner without stopping";
    EXPECT_LE(m.deviation, tolerance + 1e-9) << c.what;
    EXPECT_GE(m.deviation, 0.3 * tolerance) << c.what << ": the corner is blended";
    EXPECT_LE(m.jump, 1e-5) << c.what << ": x, y and θ, a tenth of the core's tolerance";
    EXPECT_LE(theta.rate_step, 1e-5) << c.what << ": θ's rate from the sampled θ";
    EXPECT_GE(m.theta_low, lo - 1e-12) << c.what;
    EXPECT_LE(m.theta_high, hi + 1e-12) << c.what;
    EXPECT_LE(theta.acceleration, settings.angular_acceleration * 1.001) << c.what;
    const PlanVerdict v = check_plan(config.machine, config.control, blended);
    EXPECT_TRUE(v.ok) << c.what << ": " << v.reason;
    std::cout << "[measured] " << c.what << ", F3000 G64 P0.05: through the corner at "
              << m.corner_speed * 60000.0 << " mm/min, deviation " << m.deviation * 1e3
              << " mm, θ rate step at a join " << theta.rate_step << " rad/s (sampler " << m.jump
              << "), θ in [" << m.theta_low << ", " << m.theta_high << "] rad, peak θ̈ "
              << theta.acceleration << " rad/s², " << m.duration << " s against "
              << motion_duration(stopped) << " s stopped at the corner\n";
  }
}

TEST(CornerBlend, EachCornerIsBlendedOrStoppedAtWhicheverIsFaster) {
  // Where θ's window reaches into the moves, the planner times the corner both ways; the plan
  // it chooses is never slower than the blend or the stop, each planned on its own here.
  constexpr double feed = 0.05, tolerance = 0.05e-3;  // F3000, P0.05
  const Eigen::Vector2d d(1.0, 0.0);
  auto lines = [&](double angle_deg, double rate_before, double rate_after) {
    std::vector<Programmed> p{line_to(kCorner - 20e-3 * d, kCorner),
                              line_to(kCorner, kCorner + 20e-3 * rotated(d, angle_deg * kDegree))};
    p[0].theta1 = p[1].theta0 = 20e-3 * rate_before;
    p[1].theta1 = p[1].theta0 + 20e-3 * rate_after;
    return p;
  };
  struct Case {
    double angle, before, after;  ///< °, rad/m, rad/m
  };
  int blended_chosen = 0, stopped_chosen = 0;
  const MachineConfig config;
  for (const Case c : {Case{90, 10, 50}, Case{90, 10, 20}, Case{90, 10, 10}, Case{40, 10, -20},
                       Case{40, 10, 30}, Case{40, 20, 20}, Case{120, 10, 50}, Case{20, 50, -50}}) {
    const std::vector<Programmed> pieces = lines(c.angle, c.before, c.after);
    const std::vector<Segment> chosen = plan_moves(pieces, feed, tolerance, false);
    const double blended =
        motion_duration(plan_moves(pieces, feed, tolerance, false, CornerChoice::blend));
    const double stopped = motion_duration(plan_moves(pieces, feed, tolerance, true));
    const double time = motion_duration(chosen);
    const Measured m = measure(chosen, pieces, kCorner);
    const bool stops = m.corner_speed < 1e-6;
    (stops ? stopped_chosen : blended_chosen) += 1;
    std::ostringstream what;
    what << c.angle << "° corner, θ at " << c.before << " then " << c.after << " rad/m";
    EXPECT_LE(time, std::min(blended, stopped) + 1e-12) << what.str();
    EXPECT_LE(m.deviation, tolerance + 1e-9) << what.str();
    EXPECT_LE(m.jump, 1e-5) << what.str();
    EXPECT_LE(measure_theta(chosen).rate_step, 1e-5) << what.str();
    const PlanVerdict v = check_plan(config.machine, config.control, chosen);
    EXPECT_TRUE(v.ok) << what.str() << ": " << v.reason;
    std::cout << "[measured] " << what.str()
              << ", F3000 G64 P0.05: " << (stops ? "stopped" : "blended") << ", " << time
              << " s; blended " << blended << " s, stopped " << stopped << " s\n";
  }
  EXPECT_GT(blended_chosen, 0);
  EXPECT_GT(stopped_chosen, 0) << "where θ's acceleration sets the pace a stop can be faster";
  // A zigzag of 20 mm lines turning 40° and 90° in turn, θ at 10, 30, 50, 10, … rad/m: each
  // corner chosen on its two moves alone, the whole against blending or stopping at all.
  std::vector<Programmed> zigzag;
  Eigen::Vector2d at = kCorner, direction = d;
  double theta = 0.0;
  for (int k = 0; k < 8; ++k) {
    Programmed line = line_to(at, at + 20e-3 * direction);
    line.theta0 = theta;
    theta += 20e-3 * (10.0 + 20.0 * (k % 3));
    line.theta1 = theta;
    zigzag.push_back(line);
    at = line.b;
    direction = rotated(direction, (k % 2 == 0 ? 40.0 : -90.0) * kDegree);
  }
  const double chosen = motion_duration(plan_moves(zigzag, feed, tolerance, false));
  const double blended =
      motion_duration(plan_moves(zigzag, feed, tolerance, false, CornerChoice::blend));
  const double stopped = motion_duration(plan_moves(zigzag, feed, tolerance, true));
  EXPECT_LE(chosen, std::min(blended, stopped) + 1e-12);
  std::cout << "[measured] zigzag of 8 lines of 20 mm (40° and 90° corners), θ at 10 / 30 / 50 "
               "rad/m: chosen "
            << chosen << " s; all blended " << blended << " s, all stopped " << stopped << " s\n";
}

TEST(CornerBlend, ThetaTurningWithTheChordsOfAnArcBlendsWithThePath) {
  // A quarter circle R20 mm of chords, C turning 0.3 rad with it: each corner is blended, θ
  // along each blend from one chord's dθ/dS to the next one's. With C at full precision the
  // rates are the same and nothing slows; with C rounded to 0.001° (as a post-processor
  // writes it) dθ/dS jumps by up to 0.35 rad/m from chord to chord, which the blends take
  // within the angular acceleration: slower, but without a stop.
  constexpr double r = 20e-3, turn = 0.3, feed = 0.05;
  auto rounded_to_a_thousandth_degree = [](double theta) {
    return std::round(theta * 180.0 / kPi * 1000.0) / 1000.0 * kPi / 180.0;
  };
  for (const double chord : {0.1e-3, 0.5e-3})
    for (const bool rounded : {false, true}) {
      const int n = static_cast<int>(std::ceil(kPi / 2.0 * r / chord));
      const Eigen::Vector2d centre = kCorner + Eigen::Vector2d(0.0, r);
      auto point = [&](int k) {
        const double a = -kPi / 2.0 + kPi / 2.0 * k / n;
        return Eigen::Vector2d(centre + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
      };
      std::vector<Programmed> chords;
      for (int k = 0; k < n; ++k) {
        Programmed c = line_to(point(k), point(k + 1));
        c.theta0 = turn * k / n;
        c.theta1 = turn * (k + 1) / n;
        if (rounded) {
          c.theta0 = rounded_to_a_thousandth_degree(c.theta0);
          c.theta1 = rounded_to_a_thousandth_degree(c.theta1);
        }
        chords.push_back(c);
      }
      const std::vector<Segment> segments = plan(chords, feed, 0.02e-3);
      const Measured m = measure(segments, chords, point(n / 2));
      double slowest = 1e9, peak_theta_acceleration = 0.0;
      const double total = motion_duration(segments);
      double t0 = 0.0;
      for (const Segment& s : segments) {
        for (double t = 0.0; t < s.duration; t += kStep) {
          const Setpoint sp = sample(s, t);
          if (t0 + t > 0.25 * total && t0 + t < 0.75 * total)
            slowest = std::min(slowest, sp.velocity.head<2>().norm());
          peak_theta_acceleration =
              std::max(peak_theta_acceleration, std::abs(sp.acceleration.z()));
        }
        t0 += s.duration;
      }
      const ThetaMeasured theta = measure_theta(segments);
      EXPECT_LE(m.deviation, 0.02e-3 + 1e-9);
      EXPECT_LE(m.jump, 1e-5) << "x, y and θ: a tenth of what the core's plan check allows";
      EXPECT_LE(theta.rate_step, 1e-5) << "θ's rate from the sampled θ";
      if (rounded) {
        EXPECT_GE(slowest, 0.2 * feed) << "no stop inside the contour";
      } else {
        EXPECT_GE(slowest, 0.99 * feed) << "no stop and no slowdown inside the contour";
      }
      EXPECT_GE(m.theta_low, 0.0);
      EXPECT_LE(m.theta_high, chords.back().theta1 + 1e-12) << "the last C word";
      EXPECT_LE(peak_theta_acceleration, PathSettings{}.angular_acceleration * 1.001);
      const MachineConfig config;
      const PlanVerdict v = check_plan(config.machine, config.control, segments);
      EXPECT_TRUE(v.ok) << v.reason;
      std::cout << "[measured] quarter circle R20 mm of " << n << " chords of " << chord * 1e3
                << " mm, C turning " << turn << " rad with it"
                << (rounded ? " (C rounded to 0.001°)" : "") << ", F3000, G64 P0.02: deviation "
                << m.deviation * 1e3 << " mm, slowest " << slowest * 60000.0
                << " mm/min, largest velocity step at a join " << m.jump
                << " (m/s or rad/s), θ rate step " << theta.rate_step << " rad/s, θ in ["
                << m.theta_low << ", " << m.theta_high << "] rad, peak θ acceleration "
                << peak_theta_acceleration << " rad/s², " << m.duration << " s\n";
    }
}

/// The largest |θ̈| along a plan from second differences of θ sampled every kStep of the
/// plan's own time (across its joins too), independent of the sampler's θ̈.
double theta_acceleration_from_differences(const std::vector<Segment>& plan) {
  std::vector<double> theta;
  double begin = 0.0;  // s: when the current segment starts
  std::size_t k = 0;
  const double total = motion_duration(plan);
  for (double t = 0.0; t <= total; t += kStep) {
    while (k + 1 < plan.size() && t > begin + plan[k].duration) begin += plan[k++].duration;
    theta.push_back(sample(plan[k], std::min(t - begin, plan[k].duration)).pose.z());
  }
  double largest = 0.0;
  for (std::size_t i = 1; i + 1 < theta.size(); ++i)
    largest =
        std::max(largest, std::abs(theta[i + 1] - 2.0 * theta[i] + theta[i - 1]) / (kStep * kStep));
  return largest;
}

/// The lowest XY speed of the plan within `radius` of any of `points`.
double slowest_near(const std::vector<Segment>& plan, const std::vector<Eigen::Vector2d>& points,
                    double radius) {
  double slowest = 1e9;
  for (const Segment& s : plan)
    for (double t = 0.0;; t = std::min(t + kStep, s.duration)) {
      const Setpoint sp = sample(s, t);
      for (const Eigen::Vector2d& q : points)
        if ((sp.pose.head<2>() - q).norm() < radius)
          slowest = std::min(slowest, sp.velocity.head<2>().norm());
      if (t >= s.duration) break;
    }
  return slowest;
}

/// A stadium (obround) of 40 mm lines and R10 mm half circles, every join tangent, from the
/// middle of its lower line counter-clockwise, C following the direction of travel: constant
/// along the lines, turning π (100 rad/m) along each half circle.
std::vector<Programmed> stadium_following_c() {
  const double half_length = 20e-3, r = 10e-3;
  const Eigen::Vector2d x(1.0, 0.0);
  const Eigen::Vector2d bottom = kCorner - Eigen::Vector2d(0.0, r);
  std::vector<Programmed> p{line_to(bottom, bottom + half_length * x)};
  p.push_back(arc_from(p.back().b, x, r, kPi));
  p.push_back(line_to(p.back().b, p.back().b - 2.0 * half_length * x));
  p.push_back(arc_from(p.back().b, -x, r, kPi));
  p.push_back(line_to(p.back().b, bottom));
  double theta = 0.0;
  for (Programmed& piece : p) {
    piece.theta0 = theta;
    if (piece.arc) theta += kPi;
    piece.theta1 = theta;
  }
  return p;
}

TEST(CornerBlend, ATangentJoinWhereThetaChangesRateContinuesWithoutStopping) {
  // At a tangent join no blend is needed in X, Y, but θ's rate dθ/dS changes; a window over
  // the two moves' ends carries θ from one rate to the other within θ's acceleration, and the
  // feed goes on: at F where the moves hold a long enough window, slower only as θ's
  // acceleration requires where they do not (the stadium's half circles, 100 rad/m).
  constexpr double feed = 0.05, tolerance = 0.02e-3;  // F3000, P0.02
  const Eigen::Vector2d d(1.0, 0.0);
  struct Case {
    const char* what;
    std::vector<Programmed> pieces;
    double least_speed;  ///< of F, near every join
  };
  std::vector<Case> cases;
  std::vector<Programmed> line_arc{line_to(kCorner - 20e-3 * d, kCorner),
                                   arc_from(kCorner, d, 20e-3, kPi / 2)};
  line_arc[0].theta1 = line_arc[1].theta0 = 0.2;
  line_arc[1].theta1 = 0.2 + 40.0 * 20e-3 * kPi / 2;
  cases.push_back({"line into a tangent arc R20 mm, θ at 10 then 40 rad/m", line_arc, 0.99});
  std::vector<Programmed> collinear{line_to(kCorner - 20e-3 * d, kCorner),
                                    line_to(kCorner, kCorner + 20e-3 * d)};
  collinear[0].theta1 = collinear[1].theta0 = 0.2;
  collinear[1].theta1 = -0.2;
  cases.push_back(
      {"collinear lines, θ at 10 then -20 rad/m (C peaks at the join)", collinear, 0.99});
  cases.push_back(
      {"stadium 40 mm × R10 mm, C following the direction of travel", stadium_following_c(), 0.5});
  const PathSettings settings;
  const MachineConfig config;
  for (const Case& c : cases) {
    const std::vector<Segment> planned = plan_moves(c.pieces, feed, tolerance, false);
    const std::vector<Segment> stopped = plan_moves(c.pieces, feed, tolerance, true);
    std::vector<Eigen::Vector2d> joins;
    double lo = c.pieces.front().theta0, hi = lo;
    for (const Programmed& piece : c.pieces) {
      lo = std::min({lo, piece.theta0, piece.theta1});
      hi = std::max({hi, piece.theta0, piece.theta1});
    }
    for (std::size_t k = 0; k + 1 < c.pieces.size(); ++k) joins.push_back(c.pieces[k].b);
    const Measured m = measure(planned, c.pieces, joins.front());
    const ThetaMeasured theta = measure_theta(planned);
    const double differenced = theta_acceleration_from_differences(planned);
    const double slowest = slowest_near(planned, joins, 1e-3);
    EXPECT_LE(m.deviation, 1e-9) << c.what << ": tangent, nothing to cut";
    EXPECT_GE(slowest, c.least_speed * feed) << c.what << ": no stop at a join";
    EXPECT_LE(m.jump, 1e-5) << c.what << ": x, y and θ, a tenth of the core's tolerance";
    EXPECT_LE(theta.rate_step, 1e-5) << c.what << ": θ's rate from the sampled θ";
    EXPECT_LE(differenced, settings.angular_acceleration * 1.001) << c.what;
    EXPECT_GE(m.theta_low, lo - 1e-12) << c.what;
    EXPECT_LE(m.theta_high, hi + 1e-12) << c.what;
    EXPECT_LT(m.duration, motion_duration(stopped)) << c.what;
    const PlanVerdict v = check_plan(config.machine, config.control, planned);
    EXPECT_TRUE(v.ok) << c.what << ": " << v.reason;
    std::cout << "[measured] " << c.what << ", F3000 G64 P0.02: slowest within 1 mm of a join "
              << slowest * 60000.0 << " mm/min, deviation " << m.deviation * 1e3
              << " mm, θ rate step at a join " << theta.rate_step << " rad/s (sampler " << m.jump
              << "), peak θ̈ " << differenced << " rad/s² (differences; sampler "
              << theta.acceleration << "), θ in [" << m.theta_low << ", " << m.theta_high
              << "] rad, " << m.duration << " s against " << motion_duration(stopped)
              << " s stopped at the joins\n";
  }
}

/// A slot with bulging ends: 40 mm lines top and bottom, arcs of R15 mm through the ends'
/// corners, so each line meets an arc at 48.2°. Counter-clockwise from the lower left.
std::vector<Programmed> bulged_slot() {
  const double half_length = 20e-3, half_width = 10e-3, r = 15e-3;
  const double inset = std::sqrt(r * r - half_width * half_width);
  const Eigen::Vector2d ll = kCorner + Eigen::Vector2d(-half_length, -half_width);
  const Eigen::Vector2d lr = kCorner + Eigen::Vector2d(half_length, -half_width);
  const Eigen::Vector2d ur = kCorner + Eigen::Vector2d(half_length, half_width);
  const Eigen::Vector2d ul = kCorner + Eigen::Vector2d(-half_length, half_width);
  const double sweep = 2.0 * std::asin(half_width / r);
  auto arc = [&](const Eigen::Vector2d& from, const Eigen::Vector2d& centre) {
    const Eigen::Vector2d radial = (from - centre) / r;
    return arc_from(from, Eigen::Vector2d(-radial.y(), radial.x()), r, sweep);
  };
  return {line_to(ll, lr), arc(lr, kCorner + Eigen::Vector2d(half_length - inset, 0.0)),
          line_to(ur, ul), arc(ul, kCorner + Eigen::Vector2d(inset - half_length, 0.0))};
}

std::string program_of(const std::vector<Programmed>& pieces, double feed_mm_per_min,
                       const std::string& mode) {
  std::ostringstream p;
  p.precision(12);
  p << "G17 G21 G90 " << mode << "\nG0 X" << pieces[0].a.x() * 1e3 << " Y" << pieces[0].a.y() * 1e3
    << " C0\n";
  for (const Programmed& piece : pieces) {
    if (!piece.arc) {
      p << "G1 X" << piece.b.x() * 1e3 << " Y" << piece.b.y() * 1e3;
    } else {
      p << (piece.sweep > 0 ? "G3" : "G2") << " X" << piece.b.x() * 1e3 << " Y" << piece.b.y() * 1e3
        << " I" << (piece.c - piece.a).x() * 1e3 << " J" << (piece.c - piece.a).y() * 1e3;
    }
    p << " F" << feed_mm_per_min << "\n";
  }
  p << "M2\n";
  return p.str();
}

/// The motion of the program after its rapid to the contour.
std::vector<Segment> contour_of(const std::string& text) {
  const PlannedProgram planned = plan_program(parse_program(text), Pose(1.15, -0.55, 0.0), {});
  EXPECT_TRUE(planned.ok()) << (planned.ok() ? "" : to_string(planned.error()));
  if (!planned.ok()) return {};
  return {planned->segments.begin() + 1, planned->segments.end()};
}

TEST(CornerBlend, ASlotOfLinesAndArcsRunsFasterBlendedThanStoppedAtItsCorners) {
  const std::vector<Programmed> slot = bulged_slot();
  const MachineConfig config;
  for (const double feed : {3000.0, 6000.0}) {
    for (const double tolerance_mm : {0.02, 0.1}) {
      const double tolerance = tolerance_mm * 1e-3;
      std::ostringstream mode;
      mode << "G64 P" << tolerance_mm;
      const std::vector<Segment> blended = contour_of(program_of(slot, feed, mode.str()));
      const std::vector<Segment> exact = contour_of(program_of(slot, feed, "G61"));
      // Before line–arc corners blended, each was an exact stop of the continuous-path feed:
      // each move a stretch of its own, from rest to rest.
      double stopped = 0.0;
      for (const Programmed& piece : slot) {
        const PathMove move{piece.segment(), feed / 60000.0, tolerance};
        stopped += motion_duration(plan_continuous_path({&move, 1}, PathSettings{}));
      }
      const Measured m = measure(blended, slot, slot.front().b);
      EXPECT_LE(m.deviation, tolerance + 1e-9);
      EXPECT_LE(m.jump, 1e-5);
      EXPECT_GT(m.corner_speed, 0.0);
      const double time = motion_duration(blended);
      EXPECT_LT(time, stopped);
      EXPECT_LT(time, motion_duration(exact));
      const PlanVerdict v = check_plan(config.machine, config.control, blended);
      EXPECT_TRUE(v.ok) << v.reason;
      std::cout << "[measured] slot 40 × 20 mm with R15 mm ends (4 line–arc corners at 48.2°), F"
                << feed << ": " << mode.str() << " " << time << " s (deviation "
                << m.deviation * 1e3 << " mm, corners at " << m.corner_speed * 60000.0
                << " mm/min), stopped at the corners " << stopped << " s, G61 "
                << motion_duration(exact) << " s\n";
    }
  }
}

TEST(CornerBlend, PlanningLineArcCornersIsFastEnough) {
  // 250 turns of the slot as one run: 1000 line–arc corners at 48.2°, P0.02, F6000.
  std::vector<PathMove> moves;
  for (int turn = 0; turn < 250; ++turn)
    for (const Programmed& piece : bulged_slot()) moves.push_back({piece.segment(), 0.1, 0.02e-3});
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Segment> segments = plan_continuous_path(moves, PathSettings{});
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Measured m = measure(segments, bulged_slot(), bulged_slot().front().b);
  EXPECT_LE(m.deviation, 0.02e-3 + 1e-9);
  EXPECT_LE(m.jump, 1e-5);
  std::cout << "[measured] 1000 line–arc corners planned in " << seconds * 1e3 << " ms ("
            << 1000.0 / seconds << " corners/s), " << segments.size() << " segments for "
            << motion_duration(segments) << " s of motion\n";
}

}  // namespace
}  // namespace archi
