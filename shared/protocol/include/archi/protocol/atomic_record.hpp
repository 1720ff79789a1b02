#pragma once
// A trivially copyable record kept in shared memory as lock-free 64-bit words, so that a
// reader racing a writer reads torn words (caught by the seqlock or ring stamps around it)
// rather than causing undefined behaviour.
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace archi {

static_assert(std::atomic<std::uint64_t>::is_always_lock_free);
static_assert(std::atomic<std::int64_t>::is_always_lock_free);
static_assert(std::atomic<std::int32_t>::is_always_lock_free);
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

template <class T>
class AtomicRecord {
  static_assert(std::is_trivially_copyable_v<T>, "shared-memory records are plain values");
  static_assert(std::is_standard_layout_v<T>);
  static_assert(sizeof(T) % sizeof(std::uint64_t) == 0, "records are whole 64-bit words");

 public:
  static constexpr std::size_t kWords = sizeof(T) / sizeof(std::uint64_t);

  /// Relaxed word stores: order them with the fences of the seqlock or ring. Real-time.
  void store(const T& value) noexcept {
    std::uint64_t buffer[kWords];
    std::memcpy(buffer, &value, sizeof(T));
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buffer[i], std::memory_order_relaxed);
  }

  /// Relaxed word loads. Real-time.
  T load() const noexcept {
    std::uint64_t buffer[kWords];
    for (std::size_t i = 0; i < kWords; ++i) buffer[i] = words_[i].load(std::memory_order_relaxed);
    T value;
    std::memcpy(&value, buffer, sizeof(T));
    return value;
  }

 private:
  std::atomic<std::uint64_t> words_[kWords]{};
};

}  // namespace archi
