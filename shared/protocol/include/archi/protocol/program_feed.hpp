#pragma once
// A planned program on its way to the core. One that fits the core's queue (kProgramCapacity
// segments) is loaded whole and checked once. A longer one streams: its first
// kProgramCapacity segments are committed with more to follow, then, while it runs, a batch
// each time the running segment has freed room for one, each committed (so checked by the
// core against the end of what it joins) before the core runs it. Where the stream runs dry
// the core ramps the feed down to a hold at the end of what it checked and resumes when the
// next batch is, counting it in StatusSnapshot::program_starved: a slow client slows the
// program, it never faults it.
#include <cstddef>
#include <memory>
#include <optional>
#include <span>

#include "archi/protocol/client.hpp"
#include "archi/protocol/status.hpp"
#include "archi/trajectory/segment.hpp"

namespace archi {

/// Segments a streamed program is sent in once it runs (an eighth of the core's queue).
inline constexpr std::size_t kStreamBatch = kProgramCapacity / 8;

/// A program's segments, in order, for a feed to send: planned whole beforehand, or planned a
/// part at a time as they are asked for.
class SegmentSource {
 public:
  virtual ~SegmentSource() = default;
  /// Segments in the whole program, known before the first is sent.
  [[nodiscard]] virtual std::size_t size() const = 0;
  /// How many from `first` on it gives now without waiting to plan them.
  [[nodiscard]] virtual std::size_t ready(std::size_t first) const = 0;
  /// Segments [first, first + n) (within size()), valid until the next call; fewer, or none,
  /// where the source cannot give them (it says why itself).
  virtual std::span<const Segment> take(std::size_t first, std::size_t n) = 0;
};

class ProgramFeed {
 public:
  /// `program` must outlive the feed.
  explicit ProgramFeed(std::span<const Segment> program, std::size_t batch = kStreamBatch);
  /// The segments `source` gives, in order; it must outlive the feed.
  explicit ProgramFeed(SegmentSource& source, std::size_t batch = kStreamBatch);

  /// program_begin, the first part (all of it if it fits the core) and its commit: the first
  /// refusal, or the commit's reply.
  CommandReply load(CoreClient& core);

  /// While the program runs (call every few tens of ms): sends and commits the next batch if
  /// the core, by `status`, has room for it and the source has it ready; nothing otherwise. The
  /// batch's reply when one was sent. After a refusal nothing more is sent: the program holds at
  /// the end of what the core checked, and the caller stops it.
  std::optional<CommandReply> top_up(CoreClient& core, const StatusSnapshot& status);

  /// Longer than the core holds: it needs top_up() calls while it runs.
  [[nodiscard]] bool streams() const { return source_->size() > kProgramCapacity; }
  /// Every segment sent and committed.
  [[nodiscard]] bool complete() const { return committed_ == source_->size(); }
  [[nodiscard]] std::size_t committed() const { return committed_; }
  [[nodiscard]] std::size_t batches() const { return batches_; }

 private:
  /// Sends segments [committed_, committed_ + n) and commits them; a source that cannot give
  /// them all is a refusal.
  CommandReply send_part(CoreClient& core, std::size_t n);

  std::unique_ptr<SegmentSource> whole_;  ///< a program planned whole, as a source
  SegmentSource* source_;
  std::size_t batch_;
  std::size_t committed_ = 0;
  std::size_t batches_ = 0;
  bool refused_ = false;
};

}  // namespace archi
