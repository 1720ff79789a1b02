#include "archi/protocol/program_feed.hpp"

#include <algorithm>
#include <string>

#include "archi/protocol/command.hpp"

namespace archi {

namespace {

/// A program planned whole.
class WholeProgram final : public SegmentSource {
 public:
  explicit WholeProgram(std::span<const Segment> program) : program_(program) {}
  std::size_t size() const override { return program_.size(); }
  std::size_t ready(std::size_t first) const override { return program_.size() - first; }
  std::span<const Segment> take(std::size_t first, std::size_t n) override {
    return program_.subspan(first, n);
  }

 private:
  std::span<const Segment> program_;
};

}  // namespace

ProgramFeed::ProgramFeed(std::span<const Segment> program, std::size_t batch)
    : whole_(std::make_unique<WholeProgram>(program)),
      source_(whole_.get()),
      batch_(std::clamp<std::size_t>(batch, 1, kProgramCapacity)) {}

ProgramFeed::ProgramFeed(SegmentSource& source, std::size_t batch)
    : source_(&source), batch_(std::clamp<std::size_t>(batch, 1, kProgramCapacity)) {}

CommandReply ProgramFeed::send_part(CoreClient& core, std::size_t n) {
  const std::span<const Segment> part = source_->take(committed_, n);
  if (part.size() != n) {
    refused_ = true;
    CommandReply r;
    copy_text(r.text, "the program's segments from " + std::to_string(committed_ + 1) +
                          " on could not be planned");
    return r;
  }
  CommandReply r = core.send_segments(part);
  if (r.accepted) {
    const bool more = committed_ + n < source_->size();
    r = core.send(Command::program_commit(more));
  }
  if (!r.accepted) {
    refused_ = true;
    return r;
  }
  committed_ += n;
  ++batches_;
  return r;
}

CommandReply ProgramFeed::load(CoreClient& core) {
  committed_ = 0;
  batches_ = 0;
  refused_ = false;
  const CommandReply begun = core.send(Command::make(CommandKind::program_begin));
  if (!begun.accepted) {
    refused_ = true;
    return begun;
  }
  return send_part(core, std::min(source_->size(), kProgramCapacity));
}

std::optional<CommandReply> ProgramFeed::top_up(CoreClient& core, const StatusSnapshot& status) {
  if (refused_ || complete()) return std::nullopt;
  // The core keeps the running segment and those after it; the slots before it are free.
  const std::size_t held =
      static_cast<std::size_t>(status.program_segments - std::max(status.program_segment, 0));
  const std::size_t capacity = static_cast<std::size_t>(status.program_capacity);
  const std::size_t rest = source_->size() - committed_;
  const std::size_t n = std::min(batch_, rest);
  if (status.program_segments != static_cast<std::int32_t>(committed_) || held + n > capacity ||
      source_->ready(committed_) < n)
    return std::nullopt;
  return send_part(core, n);
}

}  // namespace archi
