// The client watch alone, on in-process shared memory: a holder that goes or goes quiet while
// the machine moves is a lost console, once; at rest it is not; e-stop requests are counted.
#include "client_watch.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace archi {
namespace {

constexpr std::uint64_t kToken = 42;
constexpr std::int32_t kPid = 4242;
constexpr std::int64_t kMs = 1'000'000;  ///< ns

struct ClientWatchTest : ::testing::Test {
  ClientWatchTest() {
    core->connections.pid[0].store(kPid);
    core->connections.token[0].store(kToken);
  }
  void attach(std::uint64_t token = kToken) {
    command->client.hello_version.store(kProtocolVersion);
    command->client.token.store(token);
  }
  void beat() { command->client.heartbeat.fetch_add(1); }
  std::string why(const ClientWatch::Findings& f) const { return std::string(f.why.view()); }

  std::unique_ptr<CoreArea> core = std::make_unique<CoreArea>();
  std::unique_ptr<CommandArea> command = std::make_unique<CommandArea>();
  LogRing log;
  double timeout = 0.1;  ///< s
  ClientWatch watch{SharedAreas{*core, *command}, log, timeout};
};

TEST_F(ClientWatchTest, ANewHolderIsNamedAndThePreviousHoldersCommandsAreDropped) {
  ASSERT_TRUE(command->commands.push(Command::make(CommandKind::ping)));
  attach();
  const ClientWatch::Findings f = watch.watch(0, CoreState::enabled);
  EXPECT_TRUE(f.changed);
  EXPECT_FALSE(f.lost);
  EXPECT_EQ(watch.holder(), kToken);
  EXPECT_EQ(watch.pid(), kPid);
  EXPECT_EQ(core->header.holder_token.load(), kToken);
  EXPECT_FALSE(command->commands.pop().has_value()) << "the queued command was not dropped";
  EXPECT_FALSE(watch.watch(kMs, CoreState::enabled).changed) << "nothing changed since";
}

TEST_F(ClientWatchTest, AHeartbeatThatStopsWhileMovingIsALostConsoleOnce) {
  attach();
  watch.watch(0, CoreState::moving);
  EXPECT_FALSE(watch.watch(99 * kMs, CoreState::moving).lost) << "within the timeout";
  const ClientWatch::Findings f = watch.watch(101 * kMs, CoreState::moving);
  EXPECT_TRUE(f.lost);
  EXPECT_EQ(why(f), "console lost: no heartbeat from client pid 4242 for 101 ms while moving");
  EXPECT_FALSE(watch.watch(102 * kMs, CoreState::moving).lost) << "reported once";
  beat();
  EXPECT_FALSE(watch.watch(103 * kMs, CoreState::moving).lost);
  EXPECT_TRUE(watch.watch(204 * kMs, CoreState::jogging).lost) << "quiet again";
}

TEST_F(ClientWatchTest, AHeartbeatThatGoesOnIsNoLoss) {
  attach();
  for (std::int64_t t = 0; t < 1000 * kMs; t += 50 * kMs) {
    beat();
    EXPECT_FALSE(watch.watch(t, CoreState::moving).lost) << t / kMs << " ms";
  }
}

TEST_F(ClientWatchTest, AQuietHolderAtRestIsNoLoss) {
  attach();
  watch.watch(0, CoreState::enabled);
  EXPECT_FALSE(watch.watch(500 * kMs, CoreState::enabled).lost);
  EXPECT_FALSE(watch.watch(600 * kMs, CoreState::disabled).lost);
}

TEST_F(ClientWatchTest, AHolderThatDetachesWhileMovingWithoutHandingOverIsLost) {
  attach();
  watch.watch(0, CoreState::moving);
  command->client.token.store(0);
  const ClientWatch::Findings f = watch.watch(kMs, CoreState::moving);
  EXPECT_TRUE(f.changed);
  EXPECT_TRUE(f.lost);
  EXPECT_EQ(why(f),
            "console lost: client pid 4242 released the command channel while moving without "
            "handing the motion over");
  EXPECT_EQ(watch.holder(), 0u);
}

TEST_F(ClientWatchTest, AHolderThatHandsTheMotionOverIsNoLoss) {
  attach();
  watch.watch(0, CoreState::moving);
  command->client.handover.store(1);
  command->client.token.store(0);
  const ClientWatch::Findings f = watch.watch(kMs, CoreState::moving);
  EXPECT_TRUE(f.changed);
  EXPECT_FALSE(f.lost) << why(f);
}

TEST_F(ClientWatchTest, AHolderWithAnotherProtocolVersionIsRecorded) {
  attach();
  watch.watch(0, CoreState::enabled);
  command->client.hello_version.store(kProtocolVersion + 1);
  EXPECT_TRUE(watch.watch(kMs, CoreState::enabled).changed);
  EXPECT_EQ(watch.version(), kProtocolVersion + 1);
  EXPECT_EQ(watch.rejected_version(), kProtocolVersion + 1);
}

TEST_F(ClientWatchTest, EachEstopRequestIsSeenOnce) {
  EXPECT_FALSE(watch.estop_requested(0));
  command->client.estop_requests.fetch_add(1);
  EXPECT_TRUE(watch.estop_requested(kMs));
  EXPECT_FALSE(watch.estop_requested(2 * kMs));
}

TEST(ClientWatch, EstopRequestsMadeBeforeItStartsAreNotCounted) {
  auto core = std::make_unique<CoreArea>();
  auto command = std::make_unique<CommandArea>();
  command->client.estop_requests.store(3);
  LogRing log;
  ClientWatch watch(SharedAreas{*core, *command}, log, 0.1);
  EXPECT_FALSE(watch.estop_requested(0));
}

}  // namespace
}  // namespace archi
