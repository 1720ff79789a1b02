#pragma once
// One writer, any number of readers, nobody waits for anybody: the writer bumps a sequence
// number to odd, writes, bumps it to even; a reader keeps a copy only if it saw the same
// even number before and after copying (the LinuxCNC "copy whole, accept if consistent").
#include <atomic>
#include <cstdint>

#include "archi/protocol/atomic_record.hpp"

namespace archi {

template <class T>
class Seqlock {
 public:
  /// Single writer. Real-time: never waits.
  void store(const T& value) noexcept {
    const std::uint64_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    record_.store(value);
    sequence_.store(s + 2, std::memory_order_release);
  }

  /// One attempt; false if the writer was busy. Real-time.
  bool try_load(T& out) const noexcept {
    const std::uint64_t before = sequence_.load(std::memory_order_acquire);
    if (before & 1u) return false;
    out = record_.load();
    std::atomic_thread_fence(std::memory_order_acquire);
    return sequence_.load(std::memory_order_relaxed) == before;
  }

  /// Retries until a consistent copy is read (the writer holds it for microseconds).
  T load() const noexcept {
    T out;
    while (!try_load(out)) {
    }
    return out;
  }

  /// How many times it was written.
  std::uint64_t version() const noexcept { return sequence_.load(std::memory_order_acquire) / 2; }

 private:
  std::atomic<std::uint64_t> sequence_{0};
  AtomicRecord<T> record_;
};

}  // namespace archi
