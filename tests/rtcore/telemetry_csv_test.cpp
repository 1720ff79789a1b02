// Telemetry as CSV: every column holds the field its header names, in its header's unit, and
// the header and a row have the same columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "archi/protocol/telemetry_csv.hpp"

namespace archi {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  return out;
}

TEST(TelemetryCsv, EveryColumnIsTheFieldItNames) {
  TelemetrySample s;
  s.tick = 123456789012;
  s.time = 61.7285;
  s.desired = {1.25, -0.625, radians(30.0)};
  s.measured = {1.2500123, -0.6250456, radians(29.99)};
  s.error = {-0.0000123, 0.0000456, radians(0.01)};
  s.drive_position = {0.101, 0.202, 0.303, 0.404};
  s.drive_force = {-12.5, 33.25, 718.0, -749.5};
  s.wrench = {10.0, -20.0, 3.5};
  s.internal_force = -42.0;
  s.feed = 0.75;
  s.state = CoreState::moving;
  s.fault = FaultCode::none;
  s.strategy = Strategy::min_euclidean;
  s.program_line = 120;
  s.flags = kDrivesEnabled | kRealtime;
  s.wake_latency_ns = 12500;
  s.compute_ns = 3250;

  const std::vector<std::string> names = split(telemetry_csv_header());
  std::string row;
  append_telemetry_csv_row(row, s);
  ASSERT_EQ(row.back(), '\n');
  row.pop_back();
  const std::vector<std::string> cells = split(row);
  ASSERT_EQ(cells.size(), names.size());
  ASSERT_EQ(names.size(), telemetry_fields().size());
  std::map<std::string, std::string> by_name;
  for (std::size_t i = 0; i < names.size(); ++i) by_name[names[i]] = cells[i];
  ASSERT_EQ(by_name.size(), names.size()) << "no column twice";

  auto number = [&](const char* name) { return std::stod(by_name.at(name)); };
  EXPECT_EQ(by_name.at("tick"), "123456789012");
  EXPECT_DOUBLE_EQ(number("time_s"), 61.7285);
  EXPECT_DOUBLE_EQ(number("x_d_m"), 1.25);
  EXPECT_DOUBLE_EQ(number("theta_d_deg"), 30.0);
  EXPECT_NEAR(number("y_m"), -0.6250456, 1e-9);
  EXPECT_NEAR(number("theta_deg"), 29.99, 1e-7);
  EXPECT_NEAR(number("err_x_mm"), -0.0123, 1e-9);
  EXPECT_NEAR(number("err_y_mm"), 0.0456, 1e-9);
  EXPECT_NEAR(number("err_theta_deg"), 0.01, 1e-9);
  EXPECT_DOUBLE_EQ(number("q4_m"), 0.404);
  EXPECT_DOUBLE_EQ(number("f1_N"), -12.5);
  EXPECT_DOUBLE_EQ(number("f3_N"), 718.0);
  EXPECT_DOUBLE_EQ(number("f4_N"), -749.5);
  EXPECT_DOUBLE_EQ(number("fy_N"), -20.0);
  EXPECT_DOUBLE_EQ(number("mz_Nm"), 3.5);
  EXPECT_DOUBLE_EQ(number("lambda_N"), -42.0);
  EXPECT_DOUBLE_EQ(number("feed"), 0.75);
  EXPECT_EQ(by_name.at("state"), state_name(CoreState::moving));
  EXPECT_EQ(by_name.at("fault"), fault_name(FaultCode::none));
  EXPECT_EQ(by_name.at("strategy"), strategy_name(Strategy::min_euclidean));
  EXPECT_EQ(by_name.at("program_line"), "120");
  EXPECT_EQ(by_name.at("flags"), std::to_string(kDrivesEnabled | kRealtime));
  EXPECT_DOUBLE_EQ(number("wake_latency_us"), 12.5);
  EXPECT_DOUBLE_EQ(number("compute_us"), 3.25);
}

TEST(TelemetryCsv, RowsAppendWithoutTouchingWhatIsThere) {
  std::string text = "kept\n";
  append_telemetry_csv_row(text, TelemetrySample{});
  append_telemetry_csv_row(text, TelemetrySample{});
  EXPECT_EQ(text.rfind("kept\n", 0), 0u);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3);
}

}  // namespace
}  // namespace archi
