#include "archi/protocol/program_feed.hpp"

#include <algorithm>

#include "archi/protocol/command.hpp"

namespace archi {

ProgramFeed::ProgramFeed(std::span<const Segment> program, std::size_t batch)
    : program_(program), batch_(std::clamp<std::size_t>(batch, 1, kProgramCapacity)) {}

CommandReply ProgramFeed::send_part(CoreClient& core, std::size_t n) {
  CommandReply r = core.send_segments(program_.subspan(committed_, n));
  if (r.accepted) {
    const bool more = committed_ + n < program_.size();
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
  return send_part(core, std::min(program_.size(), kProgramCapacity));
}

std::optional<CommandReply> ProgramFeed::top_up(CoreClient& core, const StatusSnapshot& status) {
  if (refused_ || complete()) return std::nullopt;
  // The core keeps the running segment and those after it; the slots before it are free.
  const std::size_t held =
      static_cast<std::size_t>(status.program_segments - std::max(status.program_segment, 0));
  const std::size_t capacity = static_cast<std::size_t>(status.program_capacity);
  const std::size_t rest = program_.size() - committed_;
  const std::size_t n = std::min(batch_, rest);
  if (status.program_segments != static_cast<std::int32_t>(committed_) || held + n > capacity)
    return std::nullopt;
  return send_part(core, n);
}

}  // namespace archi
