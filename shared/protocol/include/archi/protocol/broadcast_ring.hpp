#pragma once
// One producer that never waits, any number of readers each with its own cursor: the
// telemetry ring. Record n goes to slot n mod Capacity with a stamp 2n+1 while written and
// 2n+2 once complete; a reader that finds another stamp, or a different one after copying,
// knows record n was overwritten and counts it as dropped.
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "archi/protocol/atomic_record.hpp"

namespace archi {

template <class T, std::size_t Capacity>
class BroadcastRing {
  static_assert(Capacity > 0 && (Capacity & (Capacity - 1)) == 0, "capacity: a power of two");

 public:
  static constexpr std::size_t kCapacity = Capacity;

  /// Producer only. Real-time: never waits.
  void publish(const T& value) noexcept {
    const std::uint64_t n = published_.load(std::memory_order_relaxed);
    Slot& slot = slots_[n & (Capacity - 1)];
    slot.stamp.store(2 * n + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    slot.record.store(value);
    slot.stamp.store(2 * n + 2, std::memory_order_release);
    published_.store(n + 1, std::memory_order_release);
  }

  /// Records published so far; the next record's number.
  std::uint64_t published() const noexcept { return published_.load(std::memory_order_acquire); }

  /// Reads from `cursor` up to `max` records into `out`, advancing `cursor` past what was
  /// read and what was lost; adds the lost ones to `dropped`. Returns the count read.
  std::size_t read(std::uint64_t& cursor, T* out, std::size_t max,
                   std::uint64_t& dropped) const noexcept {
    std::size_t count = 0;
    while (count < max) {
      const std::uint64_t end = published();
      if (cursor >= end) break;
      if (end - cursor > Capacity) {  // lapped: the oldest still there is end − Capacity
        dropped += end - Capacity - cursor;
        cursor = end - Capacity;
      }
      const Slot& slot = slots_[cursor & (Capacity - 1)];
      const std::uint64_t before = slot.stamp.load(std::memory_order_acquire);
      if (before == 2 * cursor + 2) {
        T value = slot.record.load();
        std::atomic_thread_fence(std::memory_order_acquire);
        if (slot.stamp.load(std::memory_order_relaxed) == before) {
          out[count++] = value;
          ++cursor;
          continue;
        }
      }
      ++dropped;  // overwritten while we looked
      ++cursor;
    }
    return count;
  }

 private:
  struct Slot {
    std::atomic<std::uint64_t> stamp{0};
    AtomicRecord<T> record;
  };
  alignas(64) std::atomic<std::uint64_t> published_{0};
  alignas(64) Slot slots_[Capacity];
};

}  // namespace archi
