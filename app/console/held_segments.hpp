#pragma once
// A program planned whole, held in memory and shared, as a ProgramFeed takes it
// (protocol/program_feed.hpp): every segment ready at once. What the console sends when it has
// all of a motion's segments (a move at the fastest feed, a program at the time-optimal feed).
#include <algorithm>
#include <functional>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "archi/protocol/program_feed.hpp"

namespace archi::console {

class HeldSegments final : public SegmentSource {
 public:
  explicit HeldSegments(std::shared_ptr<const std::vector<Segment>> segments)
      : segments_(std::move(segments)) {}
  std::size_t size() const override { return segments_->size(); }
  std::size_t ready(std::size_t first) const override { return size() - std::min(first, size()); }
  std::span<const Segment> take(std::size_t first, std::size_t n) override {
    return std::span<const Segment>(*segments_).subspan(first, std::min(n, ready(first)));
  }

 private:
  std::shared_ptr<const std::vector<Segment>> segments_;
};

/// What makes a HeldSegments of `segments` each time it is called.
inline std::function<std::unique_ptr<SegmentSource>()> held_segments(
    std::vector<Segment> segments) {
  return [held = std::make_shared<const std::vector<Segment>>(std::move(segments))] {
    return std::make_unique<HeldSegments>(held);
  };
}

}  // namespace archi::console
