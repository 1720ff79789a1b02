// Work offsets with real processes: set through archi-ctl, kept across a restart of
// archi-rtcore with the same --state-dir, touch off at the current pose, and a state file the
// core refuses (it starts with zeros and says so in its log and its status).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "process_harness.hpp"

namespace archi {
namespace {

class WorkOffsetProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("archi-offsets-process-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::unique_ptr<test::Process> start(const std::string& shm) {
    return test::start_core(shm, {"--no-realtime", "--state-dir", dir_.string()});
  }

  std::filesystem::path dir_;
};

TEST_F(WorkOffsetProcess, SetThroughArchiCtlAndKeptAcrossACoreRestart) {
  const std::string shm = test::unique_shm_name();
  const Pose g55(0.1, -0.2, radians(30.0));
  const Pose g92(0.001, 0.0, 0.0);
  {
    auto core = start(shm);
    test::connect_when_up(shm);
    auto [rc, out] = test::ctl(shm, {"offset", "G55", "--set", "0.1,-0.2,30"});
    ASSERT_EQ(rc, 0) << out;
    std::tie(rc, out) = test::ctl(shm, {"offset", "--select", "g55"});
    ASSERT_EQ(rc, 0) << out;
    std::tie(rc, out) = test::ctl(shm, {"offset", "G92", "--set", "0.001,0,0"});
    ASSERT_EQ(rc, 0) << out;
    core->kill(SIGTERM);
    ASSERT_EQ(core->wait(std::chrono::seconds(5)), 0) << core->output();
  }
  auto core = start(shm);
  CoreClient client = test::connect_when_up(shm);
  ASSERT_TRUE(test::status_republished(client, 0));
  const StatusSnapshot s = client.status();
  EXPECT_EQ(s.work_offsets.active, 2);
  EXPECT_EQ(from_wire(s.work_offsets.system[1]), g55) << "bit for bit through the file";
  EXPECT_EQ(from_wire(s.work_offsets.g92), g92);
  EXPECT_NE(s.work_offsets_message().find("kept in"), std::string::npos)
      << s.work_offsets_message();
  EXPECT_NE(core->output().find("G55 active"), std::string::npos) << core->output();

  auto [rc, out] = test::ctl(shm, {"offset"});
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("G55 *     0.100000    -0.200000      30.0000   active"), std::string::npos)
      << out;
  std::tie(rc, out) = test::ctl(shm, {"status", "--json"});
  ASSERT_EQ(rc, 0) << out;
  const auto json = nlohmann::json::parse(out);
  EXPECT_EQ(json["work_offsets"]["active"], "G55");
  EXPECT_DOUBLE_EQ(json["work_offsets"]["G55"]["y_m"].get<double>(), -0.2);
  EXPECT_NEAR(json["work_offsets"]["shift"]["x_m"].get<double>(), 0.101, 1e-12);
}

TEST_F(WorkOffsetProcess, TouchOffMakesTheCurrentPoseTheZero) {
  const std::string shm = test::unique_shm_name();
  auto core = start(shm);
  CoreClient client = test::connect_when_up(shm);
  ASSERT_TRUE(test::status_republished(client, 0));
  auto [rc, out] = test::ctl(shm, {"offset", "G57", "--here"});
  ASSERT_EQ(rc, 0) << out;
  ASSERT_TRUE(test::status_republished(client, client.status().tick));
  const StatusSnapshot s = client.status();
  // The drives are off: the simulated nacelle rests where it started, to the encoders' count.
  EXPECT_LT((from_wire(s.work_offsets.system[3]) - test::kStart).norm(), 1e-5) << out;
  EXPECT_EQ(s.work_offsets.active, 1) << "touching off G57 does not select it";
}

TEST_F(WorkOffsetProcess, UsageAndRefusalsHaveTheirExitCodes) {
  const std::string shm = test::unique_shm_name();
  auto core = start(shm);
  test::connect_when_up(shm);
  EXPECT_EQ(test::ctl(shm, {"offset", "G60", "--here"}).first, 2);
  EXPECT_EQ(test::ctl(shm, {"offset", "--select", "G92"}).first, 2);
  EXPECT_EQ(test::ctl(shm, {"offset", "G54"}).first, 2);
  EXPECT_EQ(test::ctl(shm, {"offset", "G54", "--set", "1,2"}).first, 2);
  EXPECT_EQ(test::ctl(shm, {"offset", "G54", "--set", "2000,0,0"}).first, 1);
}

TEST_F(WorkOffsetProcess, AMalformedStateFileStartsTheCoreWithZerosAndSaysSo) {
  const std::filesystem::path file = dir_ / "work-offsets.toml";
  std::ofstream(file) << "format = \"archi-work-offsets\"\nversion = 1\nactive = [\n";
  const std::string shm = test::unique_shm_name();
  auto core = start(shm);
  CoreClient client = test::connect_when_up(shm);
  ASSERT_TRUE(test::status_republished(client, 0));
  const StatusSnapshot s = client.status();
  EXPECT_EQ(s.work_offsets, WorkOffsets{});
  EXPECT_NE(s.work_offsets_message().find("RESET TO ZERO"), std::string::npos)
      << s.work_offsets_message();
  const std::string log = core->output();
  EXPECT_NE(log.find("WORK OFFSETS RESET TO ZERO"), std::string::npos) << log;
  EXPECT_NE(log.find(file.string() + " is not valid TOML"), std::string::npos) << log;
  EXPECT_TRUE(std::filesystem::exists(file.string() + ".bad"));
  // The machine works: a new offset is kept in a fresh file.
  auto [rc, out] = test::ctl(shm, {"offset", "G54", "--set", "0.01,0,0"});
  ASSERT_EQ(rc, 0) << out;
  ASSERT_TRUE(
      test::wait_until(std::chrono::seconds(2), [&] { return std::filesystem::exists(file); }));
}

}  // namespace
}  // namespace archi
