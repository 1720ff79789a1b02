#pragma once
// Single-producer single-consumer ring of fixed-size records, lock-free, usable in shared
// memory (lock-free atomics are address-free) or inside one process. Neither side waits:
// push fails when full, pop when empty.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "archi/protocol/atomic_record.hpp"

namespace archi {

template <class T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity > 0 && (Capacity & (Capacity - 1)) == 0, "capacity: a power of two");

 public:
  static constexpr std::size_t kCapacity = Capacity;

  /// Producer only. false when full. Real-time.
  bool push(const T& value) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= Capacity) return false;
    slots_[head & (Capacity - 1)].store(value);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer only. Nothing when empty. Indices that say more than Capacity records are
  /// queued were damaged (the ring is in memory other processes write): the consumer drops
  /// everything queued rather than read garbage forever. Real-time.
  std::optional<T> pop() noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    if (tail == head) return std::nullopt;
    if (head - tail > Capacity) {
      tail_.store(head, std::memory_order_release);
      return std::nullopt;
    }
    T value = slots_[tail & (Capacity - 1)].load();
    tail_.store(tail + 1, std::memory_order_release);
    return value;
  }

  /// Consumer only: drop everything queued (a new consumer taking over).
  void discard() noexcept {
    tail_.store(head_.load(std::memory_order_acquire), std::memory_order_release);
  }

  std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }

 private:
  alignas(64) std::atomic<std::uint64_t> head_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  alignas(64) AtomicRecord<T> slots_[Capacity];
};

}  // namespace archi
