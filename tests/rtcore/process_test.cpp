// archi-rtcore and its clients as separate processes on real shared memory: the paper's move
// seen through the telemetry, a client killed mid-move, a core killed, a second core, foreign
// processes and mismatched cores on the name (version, layout size), refused commands.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>

#include "archi/protocol/core_connection.hpp"
#include "archi/trajectory/path.hpp"
#include "fake_core.hpp"
#include "process_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::collect;
using test::connect_when_up;
using test::ctl;
using test::holding;
using test::kEnd;
using test::speed;
using test::start_core;
using test::unique_shm_name;
using test::wait_status;
using test::wait_until;

void expect_consecutive(const std::vector<TelemetrySample>& s) {
  ASSERT_FALSE(s.empty());
  std::size_t gaps = 0;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (s[i].tick != s[i - 1].tick + 1) ++gaps;
  EXPECT_EQ(gaps, 0u) << "ticks " << s.front().tick << ".." << s.back().tick;
}

TEST(RtcoreProcess, PaperMoveEveryTickDeliveredWithinThePapersErrors) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm);
  CoreClient core = connect_when_up(shm);
  const StatusSnapshot st = core.status();
  std::cout << "core: " << st.realtime_message() << "\n";
  ASSERT_TRUE(core.enable().accepted);
  ASSERT_TRUE(wait_status(core, 2s, holding))
      << "not holding after enable: " << core.status().fault_message();
  core.skip_telemetry();
  const CommandReply r = core.move_to(kEnd, 0.4, Profile::sine_ramp);
  ASSERT_TRUE(r.accepted) << r.message();
  // Until 200 samples after the move (the samples before it, while the core checked it, do
  // not count: under a sanitizer that check takes longer than 200 ticks).
  int after_move = 0;
  bool moved = false;
  const auto samples = collect(core, 5000ms, [&](const TelemetrySample& s) {
    moved = moved || s.state == CoreState::moving;
    return moved && s.state == CoreState::enabled && ++after_move > 200;
  });
  EXPECT_EQ(core.telemetry_dropped_total(), 0u);
  expect_consecutive(samples);
  std::size_t moving = 0;
  double max_xy = 0.0, max_theta = 0.0;
  for (const auto& s : samples) {
    if (s.state != CoreState::moving) continue;
    ++moving;
    max_xy = std::max({max_xy, std::abs(s.error[0]), std::abs(s.error[1])});
    max_theta = std::max(max_theta, std::abs(s.error[2]));
  }
  EXPECT_NEAR(static_cast<double>(moving), 800.0, 3.0);  // 400 ms of 500 µs ticks
  EXPECT_LT(max_xy, 0.0025);
  EXPECT_LT(max_theta, radians(0.5));
  const Pose end = from_wire(samples.back().measured);
  EXPECT_LT((end - kEnd).head<2>().norm(), 1e-4);
  EXPECT_LT(std::abs(end.z() - kEnd.z()), radians(0.01));
  std::cout << "max tracking error " << max_xy * 1000.0 << " mm, " << degrees(max_theta) << " deg; "
            << samples.size() << " samples, none lost\n";
}

TEST(RtcoreProcess, ClientKilledMidMoveStopsTheMachineAndLatches) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm);
  CoreClient watcher = connect_when_up(shm);  // reads only: never holds the command channel
  ASSERT_EQ(ctl(shm, {"enable"}).first, 0);
  test::Process mover(test::binary("archi-ctl"),
                      {"--shm-name", shm, "move", "--to", "1.35,-0.65,0", "--duration", "3"});
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (watcher.status().state != CoreState::moving && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(5ms);
  ASSERT_EQ(watcher.status().state, CoreState::moving) << mover.output();
  // Cruising (the 3 s move peaks at 0.21 m/s).
  ASSERT_TRUE(wait_status(
      watcher, 3s,
      [](const StatusSnapshot& s) { return s.state == CoreState::moving && speed(s) > 0.1; }))
      << "never reached 0.1 m/s: " << state_name(watcher.status().state);
  watcher.skip_telemetry();
  mover.kill(SIGKILL);
  const std::int64_t killed_ns = monotonic_ns();
  ASSERT_TRUE(mover.wait(2000ms));
  int at_rest = 0;
  const auto samples = collect(watcher, 4000ms, [&](const TelemetrySample& s) {
    return s.state == CoreState::fault && ++at_rest > 100;
  });
  expect_consecutive(samples);
  ASSERT_FALSE(samples.empty());
  EXPECT_GT(speed(samples.front()), 0.05) << "it was moving when the client died";
  std::int64_t stop_ns = 0, rest_ns = 0;
  for (const auto& s : samples) {
    if (!stop_ns && s.state != CoreState::moving) stop_ns = s.time_ns;
    if (!rest_ns && stop_ns && speed(s) < 0.005) rest_ns = s.time_ns;
  }
  ASSERT_NE(stop_ns, 0);
  ASSERT_NE(rest_ns, 0);
  const double to_stop = static_cast<double>(stop_ns - killed_ns) * 1e-9;
  const double to_rest = static_cast<double>(rest_ns - killed_ns) * 1e-9;
  std::cout << "client killed: stop began after " << to_stop * 1000.0
            << " ms, nacelle at rest after " << to_rest * 1000.0 << " ms\n";
  // Stated bound: console timeout 200 ms + feed ramp 100 ms + settling; 600 ms with margin.
  EXPECT_LT(to_rest, 0.6);
  EXPECT_GT(to_stop, 0.15);  // not before the heartbeat timeout
  const StatusSnapshot st = watcher.status();
  EXPECT_EQ(st.state, CoreState::fault);
  EXPECT_EQ(st.fault, FaultCode::console_lost);
  EXPECT_FALSE(st.drives_enabled);
  // A new client takes the channel, resets at rest, enables.
  CoreClient next = CoreClient::connect(shm);
  const CommandReply reset = next.reset();
  EXPECT_TRUE(reset.accepted) << reset.message();
  const CommandReply enable = next.enable();
  EXPECT_TRUE(enable.accepted) << enable.message();
}

/// Whether a core (or anything) holds the name of machine `shm`.
bool name_taken(const std::string& shm) {
  try {
    CoreConnection::open(shm);
    return true;
  } catch (const ProtocolError& e) {
    return std::string(e.what()).find("no core on") == std::string::npos;
  }
}

TEST(RtcoreProcess, KilledCoreIsSeenLostAndItsSuccessorStartsAtOnce) {
  const std::string shm = unique_shm_name();
  auto first = start_core(shm);
  CoreClient client = connect_when_up(shm);
  ASSERT_TRUE(client.core_alive());
  first->kill(SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  // Not reaped yet: a zombie, as under a console that started the core itself.
  while (client.core_alive() && std::chrono::steady_clock::now() - killed < 1s)
    std::this_thread::sleep_for(1ms);
  const auto lost_after = std::chrono::steady_clock::now() - killed;
  EXPECT_FALSE(client.core_alive());
  EXPECT_LT(lost_after, 200ms);
  std::cout << "[measured] core lost after "
            << std::chrono::duration<double, std::milli>(lost_after).count()
            << " ms (its connection closed)\n";
  EXPECT_THROW(client.ping(), ProtocolError);
  EXPECT_FALSE(name_taken(shm)) << "the kernel releases a killed core's name, zombie or not";
  ASSERT_TRUE(first->wait(2000ms));

  auto second = start_core(shm);
  CoreClient again = connect_when_up(shm);
  EXPECT_EQ(again.status().core_pid, second->pid());
  EXPECT_TRUE(again.ping().accepted);

  auto third = start_core(shm);
  const std::optional<int> rc = third->wait(5000ms);
  ASSERT_TRUE(rc) << "a second core on a live machine must refuse to start";
  EXPECT_NE(*rc, 0);
  EXPECT_NE(
      third->output().find("another archi-rtcore (pid " + std::to_string(second->pid()) + ")"),
      std::string::npos)
      << third->output();
  EXPECT_TRUE(again.core_alive()) << "the refused core must leave the live one alone";

  second->kill(SIGTERM);
  EXPECT_EQ(second->wait(3000ms), 0);
  EXPECT_FALSE(name_taken(shm)) << "the core releases its name on exit";
}

TEST(RtcoreProcess, OtherProtocolVersionIsAClearErrorOnBothSides) {
  const std::string shm = unique_shm_name();
  // A core of another version: only the frozen prefix of its hello is this build's.
  test::FakeCore other(shm, test::FakeCore::hello(kProtocolVersion + 98, 12345, 64));
  try {
    CoreClient::connect(shm);
    ADD_FAILURE() << "connect to a version " << kProtocolVersion + 98 << " core succeeded";
  } catch (const ProtocolError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("version " + std::to_string(kProtocolVersion + 98)), std::string::npos)
        << what;
    EXPECT_NE(what.find("version " + std::to_string(kProtocolVersion)), std::string::npos) << what;
  }
  auto core = start_core(shm);
  const std::optional<int> rc = core->wait(5000ms);
  ASSERT_TRUE(rc);
  EXPECT_NE(*rc, 0);
  EXPECT_NE(core->output().find("protocol version " + std::to_string(kProtocolVersion + 98)),
            std::string::npos)
      << core->output();
}

TEST(RtcoreProcess, ForeignProcessOnTheNameIsNeitherUsedNorReplaced) {
  const std::string shm = unique_shm_name();
  {
    test::FakeCore foreign(
        shm, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '!', 0, 1, 2, 3, 4, 5, 6, 7});
    try {
      CoreClient::connect(shm);
      ADD_FAILURE() << "connected to a foreign process";
    } catch (const ProtocolError& e) {
      EXPECT_NE(std::string(e.what()).find("not an ARCHI core"), std::string::npos) << e.what();
      std::cout << "[measured] client: " << e.what() << "\n";
    }
    auto core = start_core(shm);
    const std::optional<int> rc = core->wait(5000ms);
    ASSERT_TRUE(rc);
    EXPECT_NE(*rc, 0);
    EXPECT_NE(core->output().find("pid " + std::to_string(getpid())), std::string::npos)
        << core->output();
    EXPECT_NE(core->output().find("not an ARCHI core"), std::string::npos) << core->output();
    EXPECT_TRUE(name_taken(shm));
  }
  {
    // Abstract names are per socket type: a stream socket on the name is another name; the
    // core starts and its clients reach it.
    test::FakeCore stream(shm, {'x'}, SOCK_STREAM);
    auto core = start_core(shm);
    CoreClient client = connect_when_up(shm);
    EXPECT_EQ(client.status().core_pid, core->pid());
  }
  // Bound, answering nothing.
  test::FakeCore silent(shm, {});
  try {
    CoreClient::connect(shm);
    ADD_FAILURE() << "connected to a silent process";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("not an ARCHI core"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no hello within 2 s"), std::string::npos) << e.what();
  }
}

TEST(RtcoreProcess, CoreOfAnotherLayoutSizeIsAClearErrorOnBothSides) {
  const std::string shm = unique_shm_name();
  const std::uint64_t other_size = sizeof(CoreArea) / 2;
  test::FakeCore other(shm, test::FakeCore::hello(kProtocolVersion, other_size));
  try {
    CoreClient::connect(shm);
    ADD_FAILURE() << "connected to a core area of " << other_size << " bytes";
  } catch (const ProtocolError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("layout size mismatch"), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(other_size)), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(sizeof(CoreArea))), std::string::npos) << what;
  }
  auto core = start_core(shm);  // the name's holder (this process) is alive: the core must refuse
  const std::optional<int> rc = core->wait(5000ms);
  ASSERT_TRUE(rc);
  EXPECT_NE(*rc, 0);
  EXPECT_NE(core->output().find("another archi-rtcore (pid " + std::to_string(getpid()) + ")"),
            std::string::npos)
      << core->output();
}

TEST(RtcoreProcess, NameOfAGoneCoreIsFreeAtOnceAndClientsAreToldToStartOne) {
  const std::string shm = unique_shm_name();
  { test::FakeCore gone(shm, test::FakeCore::hello(kProtocolVersion + 1, 1)); }
  try {
    CoreClient::connect(shm);
    ADD_FAILURE() << "connected to a machine whose core is gone";
  } catch (const ProtocolError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no core on machine '" + shm + "'"), std::string::npos) << what;
    EXPECT_NE(what.find("start archi-rtcore"), std::string::npos) << what;
  }
  auto core = start_core(shm);
  CoreClient client = connect_when_up(shm);
  EXPECT_EQ(client.status().core_pid, core->pid());
  EXPECT_TRUE(client.ping().accepted);
}

TEST(RtcoreProcess, AHolderThatAnswersNothingAndLetsGoWithinTwoSecondsIsWaitedFor) {
  // A core killed with SIGKILL holds its name until the kernel has closed its files, and
  // answers nothing meanwhile: its successor, started at once, waits for the name.
  const std::string shm = unique_shm_name();
  std::optional<test::FakeCore> dying(std::in_place, shm, std::vector<unsigned char>{});
  auto core = start_core(shm);
  std::this_thread::sleep_for(800ms);
  EXPECT_TRUE(core->running()) << "refused a holder that answers nothing at once:\n"
                               << core->output();
  dying.reset();
  CoreClient client = connect_when_up(shm);
  EXPECT_EQ(client.status().core_pid, core->pid());
}

TEST(RtcoreProcess, ClientAnnouncingAnotherVersionIsRefusedAndRecorded) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm);
  CoreClient observer = connect_when_up(shm);
  // A client of the next version speaks to the core through the raw areas.
  const std::uint32_t other = kProtocolVersion + 1;
  auto connection = CoreConnection::open(shm);
  CommandArea& command = connection->command();
  const CoreArea& core = connection->core();
  command.client.hello_version.store(other);
  command.client.heartbeat.fetch_add(1);
  command.client.pid.store(getpid());
  command.client.token.store(connection->token());
  std::uint64_t cursor = core.replies.published();
  const auto served_by = std::chrono::steady_clock::now() + 2s;
  while (core.header.holder_token.load() != connection->token() &&
         std::chrono::steady_clock::now() < served_by)
    std::this_thread::sleep_for(100us);
  Command c = Command::make(CommandKind::enable);
  c.sequence = 77;
  c.checksum = command_checksum(c);
  ASSERT_TRUE(command.commands.push(c));
  std::optional<CommandReply> reply;
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (!reply && std::chrono::steady_clock::now() < until) {
    ReplyRecord r;
    std::uint64_t lost = 0;
    while (!reply && core.replies.read(cursor, &r, 1, lost) == 1)
      if (r.token == connection->token()) reply = r.reply;
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->sequence, 77u);
  EXPECT_FALSE(reply->accepted);
  EXPECT_EQ(reply->reason, RejectReason::version_mismatch);
  EXPECT_NE(reply->message().find("announced " + std::to_string(other)), std::string_view::npos)
      << reply->message();
  ASSERT_TRUE(wait_until(2s, [&] { return observer.status().rejected_client_version == other; }));
  EXPECT_EQ(observer.status().state, CoreState::disabled);
  command.client.token.store(0);
  core_process->kill(SIGTERM);
  ASSERT_TRUE(core_process->wait(3000ms));
  EXPECT_NE(core_process->output().find("announced protocol version " + std::to_string(other)),
            std::string::npos)
      << core_process->output();
}

// A client that sends a move or a program record by record, as the console does, waits for
// the core's plan check however long the motion is: 300 s of motion take the core far more
// than the 200 ms other commands may take, and must not be reported as a stalled core.
TEST(RtcoreProcess, RawLongMoveAndProgramWaitForTheirPlanCheck) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm);
  CoreClient core = connect_when_up(shm);
  ASSERT_TRUE(core.enable().accepted);
  const Pose slow_end(1.05, -0.55, radians(60.0));
  auto started = std::chrono::steady_clock::now();
  CommandReply r = core.send(Command::move(slow_end, 300.0, Profile::sine_ramp));
  const auto move_check = std::chrono::steady_clock::now() - started;
  EXPECT_TRUE(r.accepted) << r.message();
  EXPECT_TRUE(core.stop_program().accepted);  // along the path, then holds
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (core.status().state != CoreState::enabled && std::chrono::steady_clock::now() < until) {
    core.heartbeat();
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(core.status().state, CoreState::enabled);

  ASSERT_TRUE(core.send(Command::make(CommandKind::program_begin)).accepted);
  const Pose from = from_wire(core.status().setpoint);
  ASSERT_TRUE(core.send(Command::program_segment(line_segment(from, slow_end, 300.0))).accepted);
  started = std::chrono::steady_clock::now();
  r = core.send(Command::make(CommandKind::program_commit));
  const auto commit_check = std::chrono::steady_clock::now() - started;
  EXPECT_TRUE(r.accepted) << r.message();
  std::cout << "[measured] plan check of 300 s of motion: move "
            << std::chrono::duration<double, std::milli>(move_check).count() << " ms, program "
            << std::chrono::duration<double, std::milli>(commit_check).count() << " ms\n";
}

TEST(RtcoreProcess, BadCommandsAreRefusedWithAReasonAndNothingMoves) {
  const std::string shm = unique_shm_name();
  auto core_process = start_core(shm);
  CoreClient core = connect_when_up(shm);
  ASSERT_TRUE(core.enable().accepted);
  ASSERT_TRUE(wait_status(core, 2s, holding))
      << "not holding after enable: " << core.status().fault_message();
  const Vec3 hold = core.status().setpoint;
  Command unknown = Command::make(CommandKind::enable);
  unknown.kind = static_cast<CommandKind>(200);
  struct Case {
    const char* what;
    Command command;
    RejectReason reason;
  } cases[] = {
      {"NaN", Command::move(Pose(std::nan(""), -0.6, 0), 0.5, Profile::sine_ramp),
       RejectReason::not_finite},
      {"infinite", Command::jog(PoseRate(INFINITY, 0, 0), 0.1), RejectReason::not_finite},
      {"out of the workspace", Command::move(Pose(1.15, -0.9, 0), 1.0, Profile::sine_ramp),
       RejectReason::workspace},
      {"over-speed", Command::move(kEnd, 0.38, Profile::sine_ramp), RejectReason::drive_speed},
      {"unknown", unknown, RejectReason::unknown_command},
  };
  for (const Case& c : cases) {
    core.skip_telemetry();
    const CommandReply r = core.send(c.command);
    EXPECT_FALSE(r.accepted) << c.what;
    EXPECT_EQ(r.reason, c.reason) << c.what << ": " << r.message();
    const auto samples = collect(core, 150ms);
    ASSERT_FALSE(samples.empty());
    for (const auto& s : samples) {
      ASSERT_EQ(s.desired, hold) << c.what;
      ASSERT_LT(std::hypot(s.measured[0] - hold[0], s.measured[1] - hold[1]), 1e-5) << c.what;
      ASSERT_EQ(s.state, CoreState::enabled) << c.what;
    }
  }
}

TEST(RtcoreProcess, ArchiCtlReportsRefusalsAndALostCore) {
  const std::string shm = unique_shm_name();
  auto [rc, out] = ctl(shm, {"status"});
  EXPECT_EQ(rc, 3);
  EXPECT_NE(out.find("no core"), std::string::npos) << out;
  auto core_process = start_core(shm);
  connect_when_up(shm);
  std::tie(rc, out) = ctl(shm, {"move", "--to", "1.35,-0.65,0", "--duration", "0.4"});
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("enable first"), std::string::npos) << out;
  std::tie(rc, out) = ctl(shm, {"enable"});
  EXPECT_EQ(rc, 0) << out;
  std::tie(rc, out) = ctl(shm, {"jog", "--axis", "theta", "--speed", "30", "--seconds", "0.3"});
  EXPECT_EQ(rc, 0) << out;
  std::tie(rc, out) = ctl(shm, {"status", "--json"});
  EXPECT_EQ(rc, 0) << out;
  const nlohmann::json status = nlohmann::json::parse(out);  // throws if it is not JSON
  EXPECT_EQ(status.at("state"), "enabled") << out;
  EXPECT_EQ(status.at("drives_enabled"), true) << out;
  EXPECT_EQ(status.at("drive_force_N").size(), 4u) << out;
  std::tie(rc, out) = ctl(shm, {"move", "--to", "1.35,-0.65,0", "--duration", "0.4"});
  EXPECT_EQ(rc, 0) << out;
  std::tie(rc, out) = ctl(shm, {"strategy", "bogus"});
  EXPECT_EQ(rc, 2) << out;
}

}  // namespace
}  // namespace archi
