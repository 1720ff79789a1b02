#pragma once
// Plain value types for the shared-memory records. Eigen's fixed vectors are not trivially
// copyable, so the records carry std::array and convert at the edges.
#include <array>
#include <cstddef>
#include <cstring>
#include <string_view>

#include "archi/model/pose.hpp"

namespace archi {

using Vec3 = std::array<double, 3>;  ///< a Pose, PoseRate or Wrench on the wire
using Vec4 = std::array<double, 4>;  ///< one value per drive on the wire

/// Bytes of every text on the wire and in the core (reply texts, fault and real-time lines,
/// planner summaries), the terminating NUL included: room for a plan check's refusal whole
/// (segment, time, pose, what and what to do), about 200 characters.
inline constexpr std::size_t kTextCapacity = 256;

inline Vec3 to_wire(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }
inline Vec4 to_wire(const DriveVector& v) { return {v[0], v[1], v[2], v[3]}; }
inline Eigen::Vector3d from_wire(const Vec3& v) { return {v[0], v[1], v[2]}; }
inline DriveVector from_wire(const Vec4& v) { return DriveVector(v[0], v[1], v[2], v[3]); }

/// Copies `text` into a fixed char array, truncated, always NUL-terminated. Real-time.
template <std::size_t N>
void copy_text(char (&out)[N], std::string_view text) {
  const std::size_t n = text.size() < N - 1 ? text.size() : N - 1;
  std::memcpy(out, text.data(), n);
  std::memset(out + n, 0, N - n);
}

/// The NUL-terminated contents of a fixed char array (never reads past it).
template <std::size_t N>
std::string_view text_of(const char (&in)[N]) {
  std::size_t n = 0;
  while (n < N && in[n] != '\0') ++n;
  return {in, n};
}

}  // namespace archi
