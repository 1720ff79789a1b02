#include "sample_ring.hpp"

#include <stdexcept>

namespace archi::console {

SampleRing::SampleRing(std::size_t capacity) : capacity_(capacity), time_(capacity) {
  if (capacity == 0) throw std::invalid_argument("SampleRing: capacity must be positive");
  for (auto& v : values_) v.resize(capacity);
}

void SampleRing::clear() {
  head_ = 0;
  size_ = 0;
}

void SampleRing::append(const PlotSample& s) {
  if (size_ > 0 && s.time_s < newest_time()) clear();
  std::size_t at;
  if (size_ < capacity_) {
    at = slot(size_);
    ++size_;
  } else {
    at = head_;
    head_ = head_ + 1 == capacity_ ? 0 : head_ + 1;
  }
  time_[at] = s.time_s;
  for (int d = 0; d < 4; ++d) values_[static_cast<std::size_t>(d)][at] = s.force_N[d];
  values_[static_cast<std::size_t>(Channel::error_x_mm)][at] = s.error_x_mm;
  values_[static_cast<std::size_t>(Channel::error_y_mm)][at] = s.error_y_mm;
  values_[static_cast<std::size_t>(Channel::error_theta_deg)][at] = s.error_theta_deg;
  values_[static_cast<std::size_t>(Channel::internal_N)][at] = s.internal_N;
  ++total_;
}

std::size_t SampleRing::lower_bound(double t) const {
  std::size_t lo = 0, hi = size_;
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (time(mid) < t)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

}  // namespace archi::console
