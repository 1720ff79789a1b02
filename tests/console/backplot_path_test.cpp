// The backplot's path in bounded memory (backplot_path.hpp): a short program keeps its
// segments as they are; a long one is kept in at most the bound of pieces, in program order,
// each program point within twice the tolerance of the piece that covers its line, G0 and feed
// never joined.
#include "backplot_path.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "archi/trajectory/path.hpp"

namespace archi::console {
namespace {

/// `n` chords of 0.05 mm round a circle of 50 mm about (1.15, −0.55) m, one line each.
std::vector<Segment> chords(int n) {
  std::vector<Segment> out;
  const double step = 0.05e-3 / 0.05;  // rad a chord
  Pose from(1.2, -0.55, 0.0);
  for (int k = 1; k <= n; ++k) {
    const Pose to(1.15 + 0.05 * std::cos(k * step), -0.55 + 0.05 * std::sin(k * step), 0.0);
    Segment s = line_segment(from, to, 1e-3, Profile::path);
    s.source_line = k;
    out.push_back(s);
    from = to;
  }
  return out;
}

double distance_to_piece(const Eigen::Vector2d& p, const Segment& piece) {
  const Eigen::Vector2d a = piece.start.head<2>(), ab = piece.end.head<2>() - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-30), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

TEST(BackplotPath, AShortProgramKeepsItsSegments) {
  const std::vector<Segment> program = chords(1000);
  BackplotPath path;
  for (const Segment& s : program) path.add(s, false);
  ASSERT_EQ(path.pieces().size(), program.size());
  EXPECT_EQ(path.tolerance(), 0.0);
  for (std::size_t k = 0; k < program.size(); ++k) EXPECT_EQ(path.pieces()[k].end, program[k].end);
}

TEST(BackplotPath, ALongProgramIsBoundedAndStaysOnItsPath) {
  const std::vector<Segment> program = chords(200'000);
  BackplotPath path(4096);
  for (std::size_t k = 0; k < program.size(); ++k) path.add(program[k], k % 50'000 == 0);
  const std::vector<Segment>& pieces = path.pieces();
  EXPECT_LE(pieces.size(), 4096u);
  EXPECT_GT(path.tolerance(), 0.0);
  EXPECT_LT(path.tolerance(), 0.1e-3) << "50 chords of a 50 mm circle join within 0.1 mm";
  // Each program point near the piece that covers its line, or the next (the joint).
  std::size_t piece = 0;
  double worst = 0.0;
  for (const Segment& s : program) {
    while (piece + 1 < pieces.size() && pieces[piece + 1].source_line <= s.source_line) ++piece;
    double d = distance_to_piece(s.end.head<2>(), pieces[piece]);
    if (piece + 1 < pieces.size())
      d = std::min(d, distance_to_piece(s.end.head<2>(), pieces[piece + 1]));
    worst = std::max(worst, d);
  }
  EXPECT_LE(worst, 2.0 * path.tolerance() + 1e-12);
  EXPECT_EQ(pieces.back().end, program.back().end);
  // The G0s stay pieces of their own.
  for (std::size_t k = 0; k < program.size(); k += 50'000) {
    const auto it = std::find_if(pieces.begin(), pieces.end(), [&](const Segment& p) {
      return p.source_line == program[k].source_line;
    });
    ASSERT_NE(it, pieces.end());
    EXPECT_TRUE(path.rapid()[static_cast<std::size_t>(it - pieces.begin())]);
  }
}

}  // namespace
}  // namespace archi::console
