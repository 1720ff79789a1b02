#pragma once
// The answers to commands (docs/design.md "Shared-memory protocol"): every reply goes to all
// readers, tagged with the token of the holder whose command it answers, and is counted for
// the status.
#include <cstdint>
#include <string_view>

#include "archi/protocol/layout.hpp"
#include "publisher.hpp"

namespace archi {

class CommandReplies {
 public:
  /// Replies go into `area`'s reply ring; each one changes the status (`publisher`).
  CommandReplies(CoreArea& area, Publisher& publisher) : area_(area), publisher_(publisher) {}

  /// Answers command `sequence` of the holder with connection `token`: accepted, or refused
  /// for `reason`, with `text` (cut to the wire's text field). Real-time.
  void reply(std::uint64_t token, std::uint32_t sequence, bool accepted, RejectReason reason,
             std::string_view text);

  /// Commands accepted and refused so far.
  [[nodiscard]] std::uint64_t accepted() const { return accepted_; }
  [[nodiscard]] std::uint64_t rejected() const { return rejected_; }

 private:
  CoreArea& area_;
  Publisher& publisher_;
  std::uint64_t accepted_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace archi
