#pragma once
// The feed along a planned program, as the Program tab plots it against the path length of C
// in x, y (mm from the program's start: where on the part, which a machinist reads from the
// drawing): the feed each line asks (its F, the rapid speed on G0) and the feed the machine
// will run (|velocity| of C of the planned setpoint). Where the second is below the first, the
// machine slows: a corner, an exact stop, a drive limit. Moves that only turn (and dwells) have
// no length here. Reduced for drawing to at most four points per column (first, smallest,
// largest, last: column_extremes.hpp), so 10⁵ segments draw as fast as ten; reduced as the
// segments come, a part at a time, so that a program of any length takes memory bounded by
// the columns, not by its segments.
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "archi/program/block.hpp"
#include "archi/program/plan_program.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi::console {

/// A feed against the path length, points in path order.
struct FeedCurve {
  std::vector<double> path_mm;
  std::vector<double> feed_mm_min;
  std::size_t size() const { return path_mm.size(); }
};

struct FeedAlongPath {
  FeedCurve programmed;  ///< F of each segment's line × the feed override (G0: the rapid speed)
  FeedCurve planned;     ///< |v| of C in x, y along the planned segments, sampled
  double length_mm = 0.0;
  bool empty() const { return planned.size() == 0; }
};

/// Columns the curves are reduced over: about the plot's width in pixels at most.
inline constexpr int kFeedColumns = 1200;

/// The feeds along segments given one at a time in path order (a program planned in windows):
/// sampled as feed_along_path() samples, over columns that widen as the path grows.
class FeedAlongPathReducer {
 public:
  explicit FeedAlongPathReducer(int columns = kFeedColumns);
  ~FeedAlongPathReducer();
  FeedAlongPathReducer(FeedAlongPathReducer&&) noexcept = default;
  FeedAlongPathReducer& operator=(FeedAlongPathReducer&&) noexcept = default;

  /// The next segment, and the feed its line programs (mm/min; nothing for a move).
  void add(const Segment& segment, std::optional<double> programmed);
  FeedAlongPath result() &&;

 private:
  struct Columns;
  std::unique_ptr<Columns> columns_;
  double length_mm_ = 0.0;
  double step_feed_ = -1.0;  ///< the programmed step being drawn
};

/// mm/min that a segment's `block` (its line's, nullptr for none) asks: F × override, the rapid
/// speed on G0; 0 for none.
double programmed_feed(const Block* block, const ProgramPlanning& planning);

/// The feeds along `segments` (planned from `program` with `planning`: their source lines
/// name its blocks). Each segment is sampled at a few instants, more where it spans several
/// columns, always at the ends and thirds of its time law (where the sine ramp's cruise begins
/// and ends). Pure, for any thread.
FeedAlongPath feed_along_path(const Program& program, std::span<const Segment> segments,
                              const ProgramPlanning& planning, int columns = kFeedColumns);

/// The planned feed along a move's `segments` (a move programs no feed: `programmed` stays
/// empty), sampled as feed_along_path() samples.
FeedAlongPath feed_along_move(std::span<const Segment> segments, int columns = kFeedColumns);

}  // namespace archi::console
