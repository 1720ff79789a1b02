#pragma once
// The references a homing search looks for, and what they give (docs/design.md "Homing"):
// while the drives move in −x, each drive's reference is its home switch's edge, or where an
// index pulse is wired, the first index pulse after that edge, taken on the position the
// backend reads (raw). Once all four are found, the correction maps raw positions to true
// ones: the configured switch position less the raw position at the reference. Core drives
// the search and the move after it; this judges each tick's readout. Real-time: no
// allocation, no lock.
#include <array>
#include <cstdint>

#include "archi/plant/drive_io.hpp"
#include "fixed_text.hpp"

namespace archi {

class HomeReferences {
 public:
  static constexpr std::uint8_t kAllDrives = 0xF;

  /// A new search: no reference found (the correction in force stays until take()).
  void clear() {
    switch_seen_ = 0;
    found_ = 0;
  }

  /// This tick's inputs (home switches, index pulses) and its positions as the backend read
  /// them (`raw`, before any correction). True once every drive's reference is found; a found
  /// reference is kept, later edges do not move it.
  bool observe(const DriveReadout& in, const DrivePositions& raw) {
    for (int i = 0; i < kDrives; ++i) {
      const auto bit = static_cast<std::uint8_t>(1u << i);
      if (found_ & bit) continue;
      if (in.home_active & bit) switch_seen_ |= bit;
      const bool index = (in.index_wired & bit) != 0;
      if ((switch_seen_ & bit) && (!index || (in.index_active & bit))) {
        found_ |= bit;
        edge_[i] = raw[i];
      }
    }
    return found_ == kAllDrives;
  }

  std::uint8_t found() const { return found_; }  ///< bit i: drive i + 1's reference found

  /// " 2 4": the drives whose reference is not found yet, for an operator's message.
  void name_missing(MessageText& t) const {
    for (int i = 0; i < kDrives; ++i)
      if (!(found_ & (1u << i))) t << " " << (i + 1);
  }

  /// The correction from the references found: true = raw + switch_position − edge.
  void take(const std::array<double, kDrives>& switch_position) {
    for (int i = 0; i < kDrives; ++i)
      correction_[i] = switch_position[static_cast<std::size_t>(i)] - edge_[i];
  }
  /// No correction: the raw positions are taken as true (a search that gave no usable pose).
  void forget() { correction_ = DrivePositions::Zero(); }

  /// The true positions of `raw` under the correction in force.
  DrivePositions corrected(const DrivePositions& raw) const { return raw + correction_; }
  const DrivePositions& correction() const { return correction_; }

 private:
  std::uint8_t switch_seen_ = 0;
  std::uint8_t found_ = 0;
  DrivePositions edge_ = DrivePositions::Zero();  ///< raw positions at the references
  DrivePositions correction_ = DrivePositions::Zero();
};

}  // namespace archi
