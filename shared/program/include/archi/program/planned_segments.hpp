#pragma once
// A program's segments planned in windows (plan_in_windows.hpp, or fastest_in_windows.hpp at
// the time-optimal feed) on a thread of their own while
// it runs, at most kPlannedAhead segments ahead of those sent: the client's memory stays
// bounded whatever the program's length, and planning never holds up its heartbeat (archi-ctl
// run, the console's Program tab). The program was planned once before it started (its
// length, time and end are known, its errors refused before anything moved); this is the same
// planning again.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "archi/program/fastest_in_windows.hpp"
#include "archi/program/plan_in_windows.hpp"
#include "archi/protocol/program_feed.hpp"

namespace archi {

/// Segments planned and not yet sent, at most: two of the core's queues.
inline constexpr std::size_t kPlannedAhead = 2 * kProgramCapacity;

class PlannedSegments final : public SegmentSource {
 public:
  /// Plans with `planner` the `total` segments its first planning gave; `sent` sees every part
  /// taken, in order.
  PlannedSegments(WindowedPlanner planner, std::size_t total,
                  std::function<void(std::span<const Segment>)> sent);
  PlannedSegments(WindowedFastestPlanner planner, std::size_t total,
                  std::function<void(std::span<const Segment>)> sent);
  ~PlannedSegments() override;
  PlannedSegments(const PlannedSegments&) = delete;
  PlannedSegments& operator=(const PlannedSegments&) = delete;

  std::size_t size() const override { return total_; }
  std::size_t ready(std::size_t first) const override;
  /// Waits for them to be planned.
  std::span<const Segment> take(std::size_t first, std::size_t n) override;
  /// Why the planning stopped short, if it did (the file changed since it was first planned).
  std::optional<ProgramError> error() const;

 private:
  /// A planner's next() and done(), whichever it is.
  struct Planner {
    std::function<ProgramResult<std::span<const Segment>>()> next;
    std::function<bool()> done;
  };
  template <typename WindowsPlanner>
  static Planner planner_of(WindowsPlanner planner);
  PlannedSegments(Planner planner, std::size_t total,
                  std::function<void(std::span<const Segment>)> sent);
  void plan();

  Planner planner_;
  std::size_t total_;
  std::function<void(std::span<const Segment>)> sent_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Segment> ahead_;  ///< planned, not taken
  std::size_t taken_ = 0;      ///< segments taken so far
  bool finished_ = false, stop_ = false;
  std::optional<ProgramError> error_;
  std::vector<Segment> part_;  ///< the last part taken
  std::thread thread_;
};

}  // namespace archi
