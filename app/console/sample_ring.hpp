#pragma once
// The console's own history of telemetry: the last minute of the quantities it plots, one
// entry per control tick, in fixed-size rings (struct of arrays, so a plot reads one channel
// without touching the others).
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace archi::console {

/// What the plots show of one telemetry sample, in the units an operator reads.
struct PlotSample {
  double time_s = 0.0;              ///< core time
  std::array<double, 4> force_N{};  ///< drive forces F1..F4
  double error_x_mm = 0.0;          ///< tracking error x_d − x
  double error_y_mm = 0.0;
  double error_theta_deg = 0.0;
  double internal_N = 0.0;  ///< λ, the null-space (internal) force
};

/// The plotted quantities, one ring each.
enum class Channel : int {
  force1 = 0,
  force2,
  force3,
  force4,
  error_x_mm,
  error_y_mm,
  error_theta_deg,
  internal_N,
};
inline constexpr int kChannels = 8;

class SampleRing {
 public:
  /// Holds the newest `capacity` samples (> 0); older ones are overwritten.
  explicit SampleRing(std::size_t capacity);

  /// Appends one sample. A time that goes backwards (a new core) clears the history first.
  void append(const PlotSample& s);
  void clear();

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  /// Every sample appended since construction (not reset by clear()).
  std::uint64_t total_appended() const { return total_; }

  /// Sample i, 0 the oldest held.
  double time(std::size_t i) const { return time_[slot(i)]; }
  double value(Channel c, std::size_t i) const {
    return values_[static_cast<std::size_t>(c)][slot(i)];
  }
  double newest_time() const { return size_ ? time(size_ - 1) : 0.0; }
  double oldest_time() const { return size_ ? time(0) : 0.0; }

  /// First index whose time is ≥ t (size() if none), by bisection.
  std::size_t lower_bound(double t) const;

  /// Raw storage for fast sequential reads: sample i is at slot(i), slots wrap at capacity().
  const double* time_data() const { return time_.data(); }
  const double* value_data(Channel c) const { return values_[static_cast<std::size_t>(c)].data(); }
  std::size_t slot(std::size_t i) const {
    const std::size_t k = head_ + i;
    return k < capacity_ ? k : k - capacity_;
  }

 private:
  std::size_t capacity_;
  std::size_t head_ = 0;  ///< slot of the oldest sample
  std::size_t size_ = 0;
  std::uint64_t total_ = 0;
  std::vector<double> time_;
  std::array<std::vector<double>, kChannels> values_;
};

}  // namespace archi::console
