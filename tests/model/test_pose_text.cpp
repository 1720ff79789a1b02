// "x,y,θ" as typed on the command lines of archi-rtcore, archi-ctl and archi-sim.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "archi/model/pose_text.hpp"

namespace archi {
namespace {

std::string refusal(const char* text) {
  try {
    parse_pose_text(text, "--to");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(PoseText, ReadsMetresMetresDegrees) {
  const Pose p = parse_pose_text("0.95,-0.5,90", "--to");
  EXPECT_DOUBLE_EQ(p.x(), 0.95);
  EXPECT_DOUBLE_EQ(p.y(), -0.5);
  EXPECT_DOUBLE_EQ(p.z(), kPi / 2.0);
  const Pose q = parse_pose_text(" +1.35 , -0.65, 720", "--to");
  EXPECT_DOUBLE_EQ(q.x(), 1.35);
  EXPECT_DOUBLE_EQ(q.y(), -0.65);
  EXPECT_DOUBLE_EQ(q.z(), 4.0 * kPi) << "θ is unlimited, not wrapped";
  EXPECT_DOUBLE_EQ(parse_pose_text("1e0,2E-1,-0", "--to").y(), 0.2);
}

TEST(PoseText, RefusesWhatIsNotThreeFiniteNumbersAndSaysWhatToWrite) {
  for (const char* bad : {"", "1,2", "1,2,3,4", "1,,3", "a,2,3", "1,2,3x", "1;2;3", "nan,0,0",
                          "0,inf,0", "1,2,1e999", "++1,2,3", ",1,2"}) {
    const std::string why = refusal(bad);
    EXPECT_NE(why, "accepted") << bad;
    EXPECT_EQ(why.rfind(std::string("--to '") + bad + "'", 0), 0u) << why;
    EXPECT_NE(why.find("e.g. 0.95,-0.5,90"), std::string::npos) << why;
  }
  EXPECT_NE(refusal("1,2").find("2 numbers instead of three"), std::string::npos) << refusal("1,2");
  EXPECT_NE(refusal("nan,0,0").find("'nan' is not finite"), std::string::npos);
  EXPECT_NE(refusal("1,2,3x").find("'3x' is not a number"), std::string::npos);
}

}  // namespace
}  // namespace archi
