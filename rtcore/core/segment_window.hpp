#pragma once
// The segments of the motion the core follows, as it holds them: a ring of slots in which
// segment i of the motion (counted from its start) sits at slot i mod slots. A move is a ring
// of one; a program a ring of kProgramCapacity (protocol/command.hpp), refilled behind the
// running segment while it streams, so that a program of any length runs in bounded memory.
#include <cstdint>

#include "archi/trajectory/segment.hpp"

namespace archi {

struct SegmentWindow {
  const Segment* slots = nullptr;
  std::int32_t size = 1;  ///< slots, a power of two

  /// Segment i of the motion: valid while it is still held (i > the newest − size). Real-time.
  const Segment& operator[](std::int32_t i) const { return slots[i & (size - 1)]; }
};

}  // namespace archi
