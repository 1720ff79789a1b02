#include "archi/program/planned_segments.hpp"

#include <algorithm>
#include <memory>
#include <utility>

namespace archi {

template <typename WindowsPlanner>
PlannedSegments::Planner PlannedSegments::planner_of(WindowsPlanner planner) {
  auto held = std::make_shared<WindowsPlanner>(std::move(planner));
  return {[held] { return held->next(); }, [held] { return held->done(); }};
}

PlannedSegments::PlannedSegments(WindowedPlanner planner, std::size_t total,
                                 std::function<void(std::span<const Segment>)> sent)
    : PlannedSegments(planner_of(std::move(planner)), total, std::move(sent)) {}

PlannedSegments::PlannedSegments(WindowedFastestPlanner planner, std::size_t total,
                                 std::function<void(std::span<const Segment>)> sent)
    : PlannedSegments(planner_of(std::move(planner)), total, std::move(sent)) {}

PlannedSegments::PlannedSegments(Planner planner, std::size_t total,
                                 std::function<void(std::span<const Segment>)> sent)
    : planner_(std::move(planner)),
      total_(total),
      sent_(std::move(sent)),
      thread_([this] { plan(); }) {}

PlannedSegments::~PlannedSegments() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void PlannedSegments::plan() {
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || ahead_.size() < kPlannedAhead; });
      if (stop_) return;
    }
    const ProgramResult<std::span<const Segment>> part = planner_.next();
    const std::lock_guard lock(mutex_);
    if (!part) error_ = part.error();
    if (part) ahead_.insert(ahead_.end(), part->begin(), part->end());
    finished_ = !part || planner_.done();
    changed_.notify_all();
    if (finished_) return;
  }
}

std::size_t PlannedSegments::ready(std::size_t first) const {
  const std::lock_guard lock(mutex_);
  return first == taken_ ? ahead_.size() : 0;
}

std::span<const Segment> PlannedSegments::take(std::size_t first, std::size_t n) {
  std::unique_lock lock(mutex_);
  part_.clear();
  if (first != taken_) return {};
  changed_.wait(lock, [&] { return finished_ || ahead_.size() >= n; });
  const std::size_t count = std::min(n, ahead_.size());
  part_.assign(ahead_.begin(), ahead_.begin() + static_cast<std::ptrdiff_t>(count));
  ahead_.erase(ahead_.begin(), ahead_.begin() + static_cast<std::ptrdiff_t>(count));
  taken_ += count;
  lock.unlock();
  changed_.notify_all();
  if (sent_) sent_(part_);
  return part_;
}

std::optional<ProgramError> PlannedSegments::error() const {
  const std::lock_guard lock(mutex_);
  return error_;
}

}  // namespace archi
