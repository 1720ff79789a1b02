// One core per machine, and nothing local can crash it (issue 11), against real archi-rtcore
// processes: the machine's name is the kernel's (a second core is refused, also with /dev/shm
// emptied; a killed core's successor starts at once); nobody, root or an operator of the
// core's group, can resize the areas or write the core area, and garbage written over every
// field of the command area while the machine moves leaves the loop running (at worst a
// controlled stop with a named fault); a user outside the group is refused with the group to
// join; the channel is held by a connection, not a process; replies go to their holder only.
#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <dirent.h>
#include <cstring>
#include <functional>
#include <random>
#include <system_error>

#include "archi/protocol/core_hello.hpp"
#include "archi/protocol/unique_fd.hpp"
#include "reliability_harness.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::connect_when_up;
using test::start_core;
using test::unique_shm_name;
using test::wait_until;

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

/// The hello and the two area descriptors, received by hand (as any local process can).
struct RawAreas {
  CoreHello hello{};
  UniqueFd link, core, command;
  std::string error;
};

RawAreas receive_areas(const std::string& shm) {
  RawAreas r;
  r.link.reset(::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0));
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  const std::string name = core_socket_name(shm);
  std::memcpy(a.sun_path, name.data(), name.size());
  if (connect(r.link.get(), reinterpret_cast<sockaddr*>(&a),
              static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size())) != 0) {
    r.error = std::string("connect: ") + std::generic_category().message(errno);
    return r;
  }
  iovec io{&r.hello, sizeof r.hello};
  alignas(cmsghdr) char control[CMSG_SPACE(2 * sizeof(int))] = {};
  msghdr msg{};
  msg.msg_iov = &io;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  pollfd p{r.link.get(), POLLIN, 0};
  if (poll(&p, 1, 2000) != 1 || recvmsg(r.link.get(), &msg, MSG_CMSG_CLOEXEC) <= 0) {
    r.error = "no hello";
    return r;
  }
  if (cmsghdr* c = CMSG_FIRSTHDR(&msg);
      c && c->cmsg_type == SCM_RIGHTS && c->cmsg_len == CMSG_LEN(2 * sizeof(int))) {
    int fds[2];
    std::memcpy(fds, CMSG_DATA(c), sizeof fds);
    r.core.reset(fds[0]);
    r.command.reset(fds[1]);
  }
  return r;
}

/// Runs `body` in a forked child as root (`unprivileged` false), or as uid 65534 keeping only
/// group `gid`, or (gid < 0) as uid/gid 65534 with no other group. The child's report comes
/// back through a pipe; its exit status is 0 when `body` returned true.
std::pair<bool, std::string> as_user(bool unprivileged, int gid,
                                     const std::function<bool(std::string&)>& body) {
  int fds[2];
  if (pipe(fds) != 0) return {false, "pipe"};
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    std::string report;
    bool ok = false;
    try {
      if (unprivileged) {
        const gid_t keep = gid >= 0 ? static_cast<gid_t>(gid) : 65534;
        if (gid >= 0 ? setgroups(1, &keep) != 0 : setgroups(0, nullptr) != 0) _exit(10);
        if (setgid(keep) != 0 || setuid(65534) != 0) _exit(11);
        // An ordinary process of that user (as after exec): its own /proc/self/fd readable.
        prctl(PR_SET_DUMPABLE, 1);
      }
      ok = body(report);
    } catch (const std::exception& e) {
      report += std::string("exception: ") + e.what();
    }
    if (write(fds[1], report.data(), report.size()) < 0) _exit(12);
    _exit(ok ? 0 : 1);
  }
  close(fds[1]);
  std::string report;
  char buffer[512];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) > 0;)
    report.append(buffer, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  return {WIFEXITED(status) && WEXITSTATUS(status) == 0, report};
}

std::string test_group_name(gid_t gid) {
  const group* g = getgrgid(gid);
  return g ? g->gr_name : std::to_string(gid);
}

gid_t core_gid(pid_t core) {
  struct stat st {};
  stat(("/proc/" + std::to_string(core)).c_str(), &st);
  return st.st_gid;
}

/// What a process can do to the areas' descriptors: nothing that resizes them or writes the
/// core area. Returns true when every attempt failed as it must.
bool try_to_damage(const std::string& shm, std::string& report) {
  RawAreas a = receive_areas(shm);
  if (!a.core || !a.command) {
    report = "no descriptors: " + a.error + " " + std::string(a.hello.message());
    return false;
  }
  bool ok = true;
  auto must_fail = [&](const char* what, bool failed) {
    if (!failed) {
      report += std::string(what) + " succeeded; ";
      ok = false;
    }
  };
  const off_t core_size = static_cast<off_t>(sizeof(CoreArea));
  const off_t command_size = static_cast<off_t>(sizeof(CommandArea));
  must_fail("ftruncate(core area, 0)", ftruncate(a.core.get(), 0) != 0);
  must_fail("ftruncate(command area, 0)", ftruncate(a.command.get(), 0) != 0);
  must_fail("ftruncate(command area, 4096)", ftruncate(a.command.get(), 4096) != 0);
  must_fail("ftruncate(command area, grow)", ftruncate(a.command.get(), command_size * 2) != 0);
  must_fail("fallocate(core area, grow)", fallocate(a.core.get(), 0, 0, core_size * 2) != 0);
  // The core area reopened read-write (its memfd is mode 0777): no writable mapping, no write.
  UniqueFd rw(open(("/proc/self/fd/" + std::to_string(a.core.get())).c_str(), O_RDWR | O_CLOEXEC));
  if (rw) {
    void* p = mmap(nullptr, static_cast<std::size_t>(core_size), PROT_READ | PROT_WRITE, MAP_SHARED,
                   rw.get(), 0);
    must_fail("mmap(core area, PROT_WRITE, MAP_SHARED)", p == MAP_FAILED);
    if (p != MAP_FAILED) munmap(p, static_cast<std::size_t>(core_size));
    const char junk[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    must_fail("pwrite(core area)", pwrite(rw.get(), junk, sizeof junk, 0) < 0);
    must_fail("fallocate(core area, punch hole)",
              fallocate(rw.get(), FALLOC_FL_PUNCH_HOLE | FALLOC_FL_KEEP_SIZE, 0, 4096) != 0);
  }
  void* ro =
      mmap(nullptr, static_cast<std::size_t>(core_size), PROT_READ, MAP_SHARED, a.core.get(), 0);
  if (ro != MAP_FAILED) {
    must_fail("mprotect(core area mapping, PROT_WRITE)",
              mprotect(ro, 4096, PROT_READ | PROT_WRITE) != 0);
    munmap(ro, static_cast<std::size_t>(core_size));
  }
  must_fail("F_ADD_SEALS(command area, F_SEAL_WRITE)",
            fcntl(a.command.get(), F_ADD_SEALS, F_SEAL_WRITE) != 0);
  struct stat st {};
  fstat(a.command.get(), &st);
  if (st.st_size != command_size) {
    report += "command area resized; ";
    ok = false;
  }
  if (ok) report += "every resize and core-area write refused";
  return ok;
}

/// Writes garbage over the command area for `duration`: each field in turn, then random
/// bytes over the whole area. Returns how many writes it made.
std::uint64_t write_garbage(const std::string& shm, std::chrono::milliseconds duration) {
  RawAreas a = receive_areas(shm);
  if (!a.command) return 0;
  const std::size_t size = sizeof(CommandArea);
  void* p = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, a.command.get(), 0);
  if (p == MAP_FAILED) return 0;
  auto* area = static_cast<CommandArea*>(p);
  auto* bytes = static_cast<unsigned char*>(p);
  std::mt19937_64 random(11);
  std::uint64_t writes = 0;
  const auto phase = duration / 8;
  auto for_a_while = [&](const std::function<void()>& step) {
    const auto end = std::chrono::steady_clock::now() + phase;
    while (std::chrono::steady_clock::now() < end) {
      step();
      ++writes;
      std::this_thread::sleep_for(50us);
    }
  };
  ClientSlot& slot = area->client;
  for_a_while([&] { slot.pid.store(static_cast<std::int32_t>(random())); });
  for_a_while([&] { slot.hello_version.store(static_cast<std::uint32_t>(random())); });
  for_a_while([&] { slot.heartbeat.store(random()); });
  for_a_while([&] { slot.handover.store(static_cast<std::uint32_t>(random())); });
  for_a_while([&] { slot.token.store(random()); });
  // The ring's indices: 64-bit words at the start of each of its first two cache lines.
  auto* ring = reinterpret_cast<unsigned char*>(&area->commands);
  for_a_while([&] {
    const std::uint64_t v = random();
    std::memcpy(ring + (random() & 1 ? 0 : 64), &v, sizeof v);
  });
  for_a_while([&] {
    for (std::size_t i = 0; i < 64; ++i)
      bytes[random() % size] = static_cast<unsigned char>(random());
  });
  for_a_while([&] {
    for (std::size_t i = 0; i + 8 <= size; i += 8) {
      const std::uint64_t v = random();
      std::memcpy(bytes + i, &v, 8);
    }
  });
  munmap(p, size);
  return writes;
}

TEST(Ownership, SecondCoreIsRefusedEvenWithDevShmEmptiedAndAKilledCoresSuccessorStartsAtOnce) {
  const std::string shm = unique_shm_name();
  auto first = start_core(shm);
  CoreClient client = connect_when_up(shm);
  // Nothing of the core is in /dev/shm: whatever is there with its name goes, and the core
  // maps no file from there. (Only this machine's own names are removed: other engineers'
  // tests share /dev/shm.)
  std::remove(("/dev/shm/" + shm).c_str());
  std::ifstream maps("/proc/" + std::to_string(first->pid()) + "/maps");
  for (std::string line; std::getline(maps, line);)
    EXPECT_EQ(line.find("/dev/shm/"), std::string::npos) << "the core maps " << line;
  auto second = start_core(shm);
  const std::optional<int> rc = second->wait(5000ms);
  ASSERT_TRUE(rc) << "a second core must refuse to start";
  EXPECT_NE(*rc, 0);
  EXPECT_NE(
      second->output().find("another archi-rtcore (pid " + std::to_string(first->pid()) + ")"),
      std::string::npos)
      << second->output();
  EXPECT_NE(second->output().find("stop it first"), std::string::npos) << second->output();
  EXPECT_TRUE(client.core_alive());
  EXPECT_TRUE(client.ping().accepted);

  first->kill(SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  auto successor = start_core(shm);  // not reaped yet: a zombie holds nothing
  std::optional<CoreClient> next;
  ASSERT_TRUE(wait_until(5s, [&] {
    try {
      next.emplace(CoreClient::connect(shm));
      return true;
    } catch (const ProtocolError&) {
      return false;
    }
  })) << successor->output();
  std::cout << "[measured] successor serving " << ms_since(killed)
            << " ms after kill -9 of the first core\n";
  EXPECT_EQ(next->status().core_pid, successor->pid());
  EXPECT_TRUE(next->ping().accepted);
  EXPECT_FALSE(client.core_alive());
}

TEST(Ownership, NeitherRootNorAnOperatorCanResizeTheAreasOrWriteTheCoreArea) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm);
  CoreClient watcher = connect_when_up(shm);
  const gid_t gid = core_gid(core->pid());
  auto [root_ok, root_report] =
      as_user(false, -1, [&](std::string& r) { return try_to_damage(shm, r); });
  EXPECT_TRUE(root_ok) << "root: " << root_report;
  std::cout << "[measured] root: " << root_report << "\n";
  auto [op_ok, op_report] =
      as_user(true, static_cast<int>(gid), [&](std::string& r) { return try_to_damage(shm, r); });
  EXPECT_TRUE(op_ok) << "uid 65534 in group " << gid << ": " << op_report;
  std::cout << "[measured] uid 65534 in the core's group: " << op_report << "\n";
  EXPECT_TRUE(watcher.core_alive());
  EXPECT_TRUE(core->running());
}

TEST(Ownership, GarbageOverTheCommandAreaWhileMovingLeavesTheLoopRunning) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", ARCHI_SOURCE_DIR "/resources/archi.toml"});
  CoreClient watcher = connect_when_up(shm);
  const gid_t gid = core_gid(core->pid());
  for (const bool unprivileged : {false, true}) {
    SCOPED_TRACE(unprivileged ? "uid 65534 in the core's group" : "root");
    {
      CoreClient mover = CoreClient::connect(shm);
      if (mover.status().state == CoreState::fault) {
        ASSERT_TRUE(mover.reset().accepted);
      }
      ASSERT_TRUE(mover.enable().accepted);
      const Pose target = unprivileged ? test::kStart : test::kEnd;
      ASSERT_TRUE(mover.move_to(target, 3.0).accepted);
      mover.detach(Detach::let_motion_finish);  // the garbage may take the channel from anyone
    }
    const std::uint64_t tick_before = watcher.status().tick;
    std::atomic<bool> lost{false};
    std::atomic<bool> done{false};
    std::thread watch([&] {
      while (!done) {
        if (!watcher.core_alive()) lost = true;
        std::this_thread::sleep_for(5ms);
      }
    });
    auto [ok, report] = as_user(unprivileged, static_cast<int>(gid), [&](std::string& r) {
      const std::uint64_t n = write_garbage(shm, 1000ms);
      r = std::to_string(n) + " garbage writes";
      return n > 0;
    });
    done = true;
    watch.join();
    EXPECT_TRUE(ok) << report;
    ASSERT_TRUE(core->running()) << "the core died: " << core->output();
    EXPECT_FALSE(lost) << "the loop stalled past the core timeout while garbage was written";
    const StatusSnapshot after = watcher.status();
    EXPECT_GT(after.tick, tick_before);
    if (after.state == CoreState::fault) {
      EXPECT_NE(after.fault, FaultCode::none);
      EXPECT_FALSE(after.fault_message().empty());
    }
    std::cout << "[measured] " << report << " (" << (unprivileged ? "uid 65534 in group" : "root")
              << "): core " << state_name(after.state) << ", fault '" << fault_name(after.fault)
              << "' " << after.fault_message() << "; " << after.tick - tick_before
              << " ticks; compute p99 " << after.loop.compute.p99_us << " us, max "
              << after.loop.compute.max_us << " us\n";
    // The machine is still commandable: a new client resets, enables and pings.
    CoreClient next = CoreClient::connect(shm);
    ASSERT_TRUE(test::wait_status(next, 5s, [](const StatusSnapshot& s) {
      return s.state != CoreState::moving && s.state != CoreState::stopping &&
             s.state != CoreState::jogging;
    }));
    if (next.status().state == CoreState::fault) {
      const CommandReply r = next.reset();
      EXPECT_TRUE(r.accepted) << r.message();
    }
    const CommandReply ping = next.ping();
    EXPECT_TRUE(ping.accepted) << ping.message();
  }
}

TEST(Ownership, UserOutsideTheCoresGroupIsRefusedWithTheGroupToJoin) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm);
  CoreClient watcher = connect_when_up(shm);
  auto [ok, report] = as_user(true, -1, [&](std::string& r) {
    try {
      CoreClient::connect(shm);
      r = "connected";
      return false;
    } catch (const ProtocolError& e) {
      r = e.what();
      return true;
    }
  });
  EXPECT_TRUE(ok) << report;
  EXPECT_NE(report.find("only members of group '" + test_group_name(core_gid(core->pid())) + "'"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("usermod -aG"), std::string::npos) << report;
  std::cout << "[measured] uid 65534 without the group: " << report << "\n";
  ASSERT_TRUE(wait_until(2s, [&] {
    return core->output().find("refused client pid") != std::string::npos;
  })) << core->output();
}

TEST(Ownership, TwoClientsInOneProcessNeverBothHoldTheChannel) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm);
  CoreClient first = connect_when_up(shm);
  CoreClient second = CoreClient::connect(shm);
  ASSERT_TRUE(first.ping().accepted);
  EXPECT_TRUE(first.holds_channel());
  try {
    second.ping();
    ADD_FAILURE() << "the second client of this process took the channel the first holds";
  } catch (const ProtocolError& e) {
    EXPECT_NE(
        std::string(e.what()).find("held by another client (pid " + std::to_string(getpid()) + ")"),
        std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(second.holds_channel());
  EXPECT_TRUE(first.ping().accepted) << "the first keeps the channel";
  first.detach();
  EXPECT_TRUE(second.ping().accepted);
  EXPECT_THROW(first.ping(), ProtocolError);
}

TEST(Ownership, AReplyForAPreviousHolderIsNeverTakenByTheNext) {
  const std::string shm = unique_shm_name();
  auto core = start_core(shm, {"--config", ARCHI_SOURCE_DIR "/resources/archi.toml"});
  CoreClient watcher = connect_when_up(shm);
  const std::uint32_t sequence = 4242;
  std::uint64_t old_token = 0;
  {
    test::RawChannel old(shm);
    ASSERT_TRUE(old.send(Command::make(CommandKind::enable)));
    // A move whose plan check takes long (300 s of motion): its answer comes after `old` is gone.
    Command move = Command::move(test::kStart, 300.0, Profile::sine_ramp);
    move.sequence = sequence;
    move.checksum = command_checksum(move);
    ASSERT_TRUE(old.command().commands.push(move));
    old_token = old.command().client.token.load();
    // Taken by the core (and handed to its planner) before the channel is released.
    ASSERT_TRUE(wait_until(2s, [&] { return old.command().commands.size() == 0; }));
  }  // connection closed, channel released
  test::RawChannel next(shm);
  const std::uint64_t next_token = next.command().client.token.load();
  ASSERT_NE(next_token, old_token);
  Command ping = Command::make(CommandKind::ping);
  ping.sequence = sequence;  // the same number: only the token tells the replies apart
  ping.checksum = command_checksum(ping);
  const auto r = next.send_raw(ping);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->message(), "pong");
  // Wait for the old move's answer and look at whom it was for: at the latest when the
  // planner gives up on it (a sanitizer build checks ten times slower).
  std::uint64_t cursor = 0;
  std::optional<ReplyRecord> old_answer;
  ASSERT_TRUE(wait_until(kPlanCheckTimeLimit + 5s, [&] {
    ReplyRecord rec;
    std::uint64_t lost = 0;
    while (next.core().replies.read(cursor, &rec, 1, lost) == 1)
      if (rec.reply.sequence == sequence && rec.reply.message() != "pong") old_answer = rec;
    return old_answer.has_value();
  }));
  EXPECT_EQ(old_answer->token, old_token)
      << "the answer to the old holder's move: " << old_answer->reply.message();
  EXPECT_NE(old_answer->token, next_token);
  std::cout << "[measured] the old holder's move answered after the next holder took over: '"
            << old_answer->reply.message() << "', tagged for the old holder only\n";
}

}  // namespace
}  // namespace archi
