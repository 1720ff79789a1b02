#include "archi/program/plan_program.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "archi/program/continuous_path.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {
namespace {

constexpr double kMmPerMetre = 1000.0;
constexpr double kSecondsPerMinute = 60.0;
constexpr double kMinLength = 1.0e-9;  ///< m: less XY motion than this is none
constexpr double kMinTurn = 1.0e-12;   ///< rad: less rotation than this is none
constexpr double kPositionLimit = kProgramValueLimit / kMmPerMetre;  ///< m
const double kAngleLimit = radians(kProgramValueLimit);              ///< rad

/// Millimetres with three decimals, for messages.
std::string mm(double metres) {
  char text[48];
  std::snprintf(text, sizeof text, "%.3f", metres * kMmPerMetre);
  return text;
}

std::string number(double v) {
  char text[48];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

double radius_tolerance(double radius) {
  return std::min(kArcRadiusTolerance_mm / kMmPerMetre, kArcRadiusTolerance_relative * radius);
}

ProgramError option_error(const std::string& message) {
  return ProgramError{0, 0, "planning options: " + message};
}

std::optional<ProgramError> check_options(const PlanJunction& from, const ProgramPlanning& o) {
  const Pose& start = from.at;
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!start.allFinite()) return option_error("the start pose is not finite (NaN or infinite)");
  if (!positive(o.rapid_speed))
    return option_error("the rapid speed must be a positive number of m/s, not " +
                        number(o.rapid_speed));
  if (!positive(o.rapid_turn_rate))
    return option_error("the rapid turn rate must be a positive number of rad/s, not " +
                        number(o.rapid_turn_rate));
  if (!positive(o.feed_override))
    return option_error("the feed override must be above 0 (1.0 is 100 %), not " +
                        number(o.feed_override));
  if (o.max_segments == 0) return option_error("the segment limit must be at least 1");
  if (!from.programmed.allFinite())
    return option_error("the programmed pose is not finite (NaN or infinite)");
  if (!valid_work_system(from.work_offsets.active))
    return option_error("the active work system must be 1..6 (G54..G59), not " +
                        std::to_string(from.work_offsets.active));
  if (!from.work_offsets.shift().allFinite())
    return option_error("a work offset is not finite (NaN or infinite)");
  if (peak_to_average_speed(o.profile) == 0.0)
    return option_error("unknown profile " + std::to_string(static_cast<int>(o.profile)) +
                        "; use sine_ramp or quintic");
  return std::nullopt;
}

class Planner {
 public:
  Planner(const PlanJunction& from, const ProgramPlanning& options)
      : options_(options),
        k_(peak_to_average_speed(options.profile)),
        offsets_(from.work_offsets),
        programmed_(from.programmed),
        at_(from.at) {}

  std::optional<ProgramError> run(const Block& b);
  /// Plans the feed moves not yet planned (before anything else moves, and at the end).
  std::optional<ProgramError> flush();
  /// Where the blocks run so far leave the planner.
  PlanJunction junction() const { return {at_, programmed_, offsets_}; }
  PlannedMotion result() && {
    motion_.end = at_;
    motion_.work_offsets = offsets_;
    return std::move(motion_);
  }

 private:
  ProgramError error(const Block& b, int column, std::string message) const {
    return ProgramError{b.line, column, std::move(message)};
  }
  std::optional<ProgramError> target(const Block& b, Pose& to) const;
  std::optional<ProgramError> straight(const Block& b, const Pose& to);
  std::optional<ProgramError> arc(const Block& b, Pose to);
  std::optional<ProgramError> push(const Block& b, Segment s);
  std::optional<ProgramError> push(int line, int column, const Segment& s);
  /// A feed move in XY: under G64 it joins the run of feed moves that flush() plans as one
  /// path; under G61 it is a segment of its own.
  std::optional<ProgramError> feed_move(const Block& b, const Segment& geometry);
  /// G54..G59 and G92 / G92.1 of `b`: the program point stays the same machine point.
  void change_work_coordinates(const Block& b);
  /// m/s along the path, or rad/s for a rotation alone (F read as degrees per minute).
  double feed_speed(const Block& b) const {
    const auto scale = options_.line_feed_scale.find(b.line);
    return *b.feed_mm_per_min / kMmPerMetre / kSecondsPerMinute * options_.feed_override *
           (scale != options_.line_feed_scale.end() ? scale->second : 1.0);
  }
  double feed_turn_rate(const Block& b) const {
    return radians(*b.feed_mm_per_min) / kSecondsPerMinute * options_.feed_override;
  }

  const ProgramPlanning& options_;
  double k_;             ///< peak over average speed of the profile
  WorkOffsets offsets_;  ///< the table, with the program's system and G92 shift in force
  Pose programmed_;      ///< where the program says the nacelle is (G91 adds to it)
  Pose at_;              ///< where the last segment ends (programmed_ within 1 nm)
  PlannedMotion motion_;
  std::vector<PathMove> run_;         ///< feed moves in XY since the last other motion
  const Block* run_block_ = nullptr;  ///< the first of them, for errors
};

std::optional<ProgramError> Planner::target(const Block& b, Pose& to) const {
  to = programmed_;
  const bool incremental = b.distance == Distance::incremental;
  struct Axis {
    const std::optional<Word>& word;
    int index;
    double scale;  // typed unit to SI
    double limit;
    const char* name;
    const char* unit;
  };
  const Axis axes[] = {
      {b.x_mm, 0, 1.0 / kMmPerMetre, kPositionLimit, "X", " mm"},
      {b.y_mm, 1, 1.0 / kMmPerMetre, kPositionLimit, "Y", " mm"},
      {b.c_deg, 2, radians(1.0), kAngleLimit, "C", "°"},
  };
  for (const Axis& a : axes) {
    if (!a.word) continue;
    const double value = a.word->value * a.scale;
    to(a.index) = incremental ? to(a.index) + value : value;
    if (!(std::abs(to(a.index)) <= a.limit))
      return error(b, a.word->column,
                   std::string(a.name) + " reaches " + number(to(a.index) / a.scale) + a.unit +
                       ", beyond ±1000000" + a.unit + "; check the incremental (G91) moves");
  }
  return std::nullopt;
}

std::optional<ProgramError> Planner::push(const Block& b, Segment s) {
  s.profile = options_.profile;
  s.source_line = b.line;
  s.spindle = b.spindle;
  s.spindle_rpm = b.spindle_rpm;
  return push(b.line, b.column, s);
}

std::optional<ProgramError> Planner::push(int line, int column, const Segment& s) {
  if (motion_.segments.size() >= options_.max_segments)
    return ProgramError{line, column,
                        "the program needs more than " + std::to_string(options_.max_segments) +
                            " segments, the most planned at once; split it into smaller "
                            "programs"};
  motion_.segments.push_back(s);
  at_ = s.end;
  return std::nullopt;
}

std::optional<ProgramError> Planner::feed_move(const Block& b, const Segment& geometry) {
  const bool blend =
      b.path == PathControl::blend || (b.path == PathControl::configured && options_.path.blend);
  if (!blend) {  // G61: on its own, at rest at both ends, F its peak speed
    if (auto e = flush()) return e;
    Segment s = geometry;
    s.duration = k_ * path_length(geometry) / feed_speed(b);
    return push(b, s);
  }
  if (run_.empty()) run_block_ = &b;
  PathMove m;
  m.geometry = geometry;
  m.geometry.source_line = b.line;
  m.geometry.spindle = b.spindle;
  m.geometry.spindle_rpm = b.spindle_rpm;
  m.feed = feed_speed(b);
  m.blend_tolerance =
      b.blend_tolerance_mm ? *b.blend_tolerance_mm / kMmPerMetre : options_.path.blend_tolerance;
  run_.push_back(m);
  at_ = geometry.end;
  return std::nullopt;
}

std::optional<ProgramError> Planner::flush() {
  if (run_.empty()) return std::nullopt;
  const std::vector<Segment> path = plan_continuous_path(run_, options_.path);
  run_.clear();
  for (const Segment& s : path)
    if (auto e = push(s.source_line, run_block_->column, s)) return e;
  return std::nullopt;
}

std::optional<ProgramError> Planner::straight(const Block& b, const Pose& to) {
  const double length = (to.head<2>() - at_.head<2>()).norm();
  const double turn = std::abs(to.z() - at_.z());
  if (length <= kMinLength && turn <= kMinTurn) return std::nullopt;  // nothing to move
  if (b.motion != Motion::rapid && length > kMinLength) {
    return feed_move(b, line_segment(at_, to, 1.0));
  }
  if (auto e = flush()) return e;
  const double duration = b.motion == Motion::rapid ? k_ * std::max(length / options_.rapid_speed,
                                                                    turn / options_.rapid_turn_rate)
                                                    : k_ * turn / feed_turn_rate(b);
  Segment s;
  s.kind = SegmentKind::line;
  s.start = at_;
  s.end = to;
  s.duration = duration;
  return push(b, s);
}

std::optional<ProgramError> Planner::arc(const Block& b, Pose to) {
  const Eigen::Vector2d start = at_.head<2>();
  const bool full_circle = (to.head<2>() - start).norm() <= kMinLength;
  if (full_circle) to.head<2>() = start;
  const Eigen::Vector2d end = to.head<2>();
  const int direction = b.motion == Motion::arc_counterclockwise ? 1 : -1;
  Eigen::Vector2d centre;
  int column = 0;
  if (b.r_mm) {
    column = b.r_mm->column;
    const double r = b.r_mm->value / kMmPerMetre;
    if (full_circle)
      return error(b, column,
                   "R cannot describe a full circle (the end point is the start "
                   "point): give the centre with I and J instead");
    const Eigen::Vector2d chord = end - start;
    const double half = chord.norm() / 2.0;
    if (half > std::abs(r) + radius_tolerance(std::abs(r)))
      return error(b, column,
                   "R" + number(b.r_mm->value) + " is too small: the end point is " +
                       mm(2.0 * half) +
                       " mm from the start, so the radius must be "
                       "at least " +
                       mm(half) + " mm");
    // LinuxCNC's rule: G2 with R > 0 or G3 with R < 0 has its centre right of the chord.
    const bool right = (direction < 0) == (r > 0.0);
    const Eigen::Vector2d across = right ? Eigen::Vector2d(chord.y(), -chord.x()) / chord.norm()
                                         : Eigen::Vector2d(-chord.y(), chord.x()) / chord.norm();
    const double offset = std::sqrt(std::max(0.0, r * r - half * half));
    centre = (start + end) / 2.0 + offset * across;
  } else if (b.i_mm || b.j_mm) {
    column = b.i_mm ? b.i_mm->column : b.j_mm->column;
    centre = start + Eigen::Vector2d(b.i_mm ? b.i_mm->value : 0.0, b.j_mm ? b.j_mm->value : 0.0) /
                         kMmPerMetre;
  } else {
    return error(b, b.column, "an arc needs its centre as I and J or its radius as R");
  }
  const double r_start = (start - centre).norm();
  const double r_end = (end - centre).norm();
  if (std::abs(r_start - r_end) > radius_tolerance(std::max(r_start, r_end)))
    return error(b, column,
                 "the arc's radius is " + mm(r_start) + " mm at its start and " + mm(r_end) +
                     " mm at its end (centre X" + mm(centre.x()) + " Y" + mm(centre.y()) +
                     "); they must agree within 0.01 mm and 0.1 %. I and J are measured from the "
                     "start point (X" +
                     mm(start.x()) + " Y" + mm(start.y()) +
                     "): check them, or give the radius with R");
  Segment s;
  s.kind = SegmentKind::arc;
  s.start = at_;
  s.end = to;
  s.center = centre;
  s.direction = static_cast<std::int8_t>(direction);
  s.duration = 1.0;
  return feed_move(b, s);
}

void Planner::change_work_coordinates(const Block& b) {
  const Pose machine = programmed_ + offsets_.shift();
  if (b.work_system) offsets_.active = *b.work_system;
  if (b.shift == WorkShift::cancel) offsets_.g92 = Vec3{};
  if (b.shift == WorkShift::set) {
    const Pose system = from_wire(offsets_.system[static_cast<std::size_t>(offsets_.active - 1)]);
    const std::optional<Word>* words[] = {&b.x_mm, &b.y_mm, &b.c_deg};
    const double scale[] = {1.0 / kMmPerMetre, 1.0 / kMmPerMetre, radians(1.0)};
    for (std::size_t k = 0; k < 3; ++k)
      if (*words[k])
        offsets_.g92[k] = machine(static_cast<Eigen::Index>(k)) -
                          system(static_cast<Eigen::Index>(k)) - (*words[k])->value * scale[k];
  }
  programmed_ = machine - offsets_.shift();
}

std::optional<ProgramError> Planner::run(const Block& b) {
  change_work_coordinates(b);
  // The spindle switches with the machine at rest, not in the middle of a blended path.
  if (!run_.empty() && run_.back().geometry.spindle != b.spindle)
    if (auto e = flush()) return e;
  if (b.dwell_s && b.dwell_s->value > 0.0) {
    if (auto e = flush()) return e;
    Segment s;
    s.kind = SegmentKind::line;
    s.start = at_;
    s.end = at_;
    s.duration = b.dwell_s->value;
    if (auto e = push(b, s)) return e;
  }
  if (!b.moves()) return std::nullopt;
  Pose to;
  if (auto e = target(b, to)) return e;
  if (b.motion != Motion::rapid && !(b.feed_mm_per_min && *b.feed_mm_per_min > 0.0))
    return error(b, b.column, "this move needs a feed: write F in mm/min, for example F600");
  const bool is_arc = b.motion == Motion::arc_clockwise || b.motion == Motion::arc_counterclockwise;
  const Pose machine = to + offsets_.shift();
  if (auto e = is_arc ? arc(b, machine) : straight(b, machine)) return e;
  programmed_ = to;
  return std::nullopt;
}

}  // namespace

double PlannedMotion::duration() const { return motion_duration(segments); }

double peak_to_average_speed(Profile profile) {
  switch (profile) {
    case Profile::sine_ramp:
      return 1.5;  // V = 1/(1 − a), a = 1/3 (docs/model.md)
    case Profile::quintic:
      return 1.875;  // ds/dτ of 10τ³ − 15τ⁴ + 6τ⁵ at τ = 1/2
    case Profile::path:
      break;  // the feed planner's own law, not one for a whole move
  }
  return 0.0;
}

PlanJunction start_junction(const Pose& start, const WorkOffsets& offsets) {
  return {start, start - offsets.shift(), offsets};
}

ProgramResult<PlannedPart> plan_program_part(std::span<const Block> blocks,
                                             const PlanJunction& from,
                                             const ProgramPlanning& options) {
  if (auto e = check_options(from, options)) return *e;
  Planner planner(from, options);
  PlannedPart part;
  part.junctions.reserve(blocks.size() + 1);
  for (const Block& b : blocks) {
    part.junctions.push_back(planner.junction());
    if (auto e = planner.run(b)) return *e;
    if (b.program_end) break;
  }
  part.junctions.push_back(planner.junction());
  if (auto e = planner.flush()) return *e;
  part.motion = std::move(planner).result();
  return part;
}

PlannedProgram plan_program(const Program& program, const Pose& start,
                            const ProgramPlanning& options) {
  ProgramResult<PlannedPart> part =
      plan_program_part(program.blocks, start_junction(start, options.work_offsets), options);
  if (!part) return part.error();
  return std::move(std::move(part).value().motion);
}

PlannedProgram plan_program(const ParsedProgram& parsed, const Pose& start,
                            const ProgramPlanning& options) {
  if (!parsed) return parsed.error();
  return plan_program(parsed.value(), start, options);
}

}  // namespace archi
