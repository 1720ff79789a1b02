#pragma once
// A program's planned path as the backplot keeps it, in memory bounded whatever the program's
// length: at most kBackplotPieces pieces, in program order. Up to that many they are its
// segments as planned. Beyond, consecutive pieces of the same kind (G0, or feed) are joined into
// one line wherever every point they pass through lies within a tolerance of it (an arc takes
// part where its chord is that near), the tolerance doubled (from a micrometre) each time the
// pieces would exceed the bound again; the pieces then lie within about twice the tolerance
// of the path. A joined piece carries the first program line it covers: the lines inside it
// are drawn, run and picked with it. A program whose pieces cannot be joined (G0 and feed
// alternating line by line) is kept whole once the tolerance reaches kMostTolerance_m.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "archi/trajectory/segment.hpp"

namespace archi::console {

inline constexpr std::size_t kBackplotPieces = std::size_t{1} << 15;
inline constexpr double kMostTolerance_m = 0.01;

class BackplotPath {
 public:
  explicit BackplotPath(std::size_t most = kBackplotPieces) : most_(most) {}

  /// The program's next planned segment, from a G0 line when `rapid`.
  void add(const Segment& segment, bool rapid);

  const std::vector<Segment>& pieces() const { return pieces_; }
  const std::vector<bool>& rapid() const { return rapid_; }
  /// m: how far the pieces may lie from the path (0: they are its segments).
  double tolerance() const { return tolerance_; }

 private:
  /// Joins `segment` to the last piece if that stays within the tolerance.
  bool join(const Segment& segment, bool rapid);
  /// Doubles the tolerance and joins the pieces again until at most 3/4 of the bound are left.
  void simplify();

  /// Points joined into the last piece, at most this many: it is checked against each.
  static constexpr std::size_t kMostInner = 256;

  std::size_t most_;
  double tolerance_ = 0.0;
  std::vector<Segment> pieces_;
  std::vector<bool> rapid_;
  std::vector<Eigen::Vector2d> inner_;  ///< what the last piece passes through
};

}  // namespace archi::console
