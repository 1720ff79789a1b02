// The loop allocates nothing: every heap allocation of this test binary goes through the
// malloc family below, which counts the ones made on the loop's thread while armed. The core
// then runs ticks with every kind of command — accepted and refused, moves, jog, programs (one
// streamed, which runs dry), e-stop, reset — against the simulated plant, through each part of
// its tick (supervisor, client watch, trajectory follower, publisher). The planner runs on its
// own (unarmed) thread, as in archi-rtcore.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "archi/trajectory/path.hpp"
#include "comedi_drives.hpp"
#include "core_harness.hpp"
#include "sim_board.hpp"

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {

thread_local bool t_armed = false;
std::atomic<long> g_allocations{0};

void count() {
  if (t_armed) g_allocations.fetch_add(1, std::memory_order_relaxed);
}

/// Counts the allocations made by this thread during its lifetime.
struct Armed {
  Armed() { t_armed = true; }
  ~Armed() { t_armed = false; }
};

}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  count();
  *out = __libc_memalign(alignment, n);
  return *out ? 0 : ENOMEM;
}
}

namespace archi {
namespace {

using test::CoreHarness;
using test::kPaperEnd;
using test::kPaperStart;

int* volatile g_sink = nullptr;  // volatile: the allocation below cannot be optimised away

TEST(AllocationFree, TheCounterSeesAnAllocation) {
  g_allocations = 0;
  {
    Armed armed;
    g_sink = new int(3);
  }
  delete g_sink;
  EXPECT_EQ(g_allocations.load(), 1);
}

TEST(AllocationFree, TicksAllocateNothingWhateverTheyAreTold) {
  CoreHarness h;
  h.serve_planner = false;
  std::atomic<bool> stop{false};
  std::thread planner([&] {
    while (!stop) {
      if (!h.planner.serve_once()) std::this_thread::yield();
    }
  });
  const Segment a = line_segment(kPaperEnd, Pose(1.15, -0.55, 0.5), 0.3);
  const Segment b = line_segment(Pose(1.15, -0.55, 0.5), kPaperEnd, 0.3);
  WorkOffsetStore offsets("/nonexistent/work-offsets.toml");  // published to, never written here
  h.core->keep_work_offsets(WorkOffsets{}, &offsets, "kept nowhere");
  h.ticks(20);  // first ticks outside the count: nothing lazy is left for the loop

  bool all_answered = true;
  long allocations = 0;
  g_allocations = 0;
  {
    Armed armed;
    all_answered &= h.accepted(Command::make(CommandKind::enable));
    h.ticks(200);
    all_answered &= h.accepted(Command::select_strategy(Strategy::two_arm, 20.0));
    all_answered &= h.accepted(Command::move(kPaperEnd, 0.4, Profile::sine_ramp));
    h.ticks(1000);
    all_answered &= !h.accepted(Command::move(Pose(NAN, 0, 0), 0.4, Profile::sine_ramp));
    all_answered &= !h.accepted(Command::move(Pose(3.0, -0.5, 0), 0.4, Profile::sine_ramp));
    all_answered &= !h.accepted(Command::move(kPaperStart, 0.3, Profile::quintic));  // too fast
    all_answered &= h.accepted(Command::select_strategy(Strategy::min_infinity, 0.0));
    all_answered &= h.accepted(Command::jog(PoseRate(0.1, 0.0, 0.5), 0.15));
    h.ticks(100);
    all_answered &= h.accepted(Command::jog(PoseRate(-0.1, 0.0, -0.5), 0.15));
    h.ticks(600);  // lease runs out, the jog ends
    all_answered &= h.accepted(Command::move(kPaperEnd, 0.3, Profile::quintic));
    h.ticks(800);
    // A streamed program that runs dry: it holds at the end of its first batch, then the
    // second batch resumes it and it ends.
    all_answered &= h.accepted(Command::make(CommandKind::program_begin));
    all_answered &= h.accepted(Command::program_segment(a));
    all_answered &= h.accepted(Command::program_commit(true));
    all_answered &= h.accepted(Command::make(CommandKind::program_start));
    h.ticks(900);
    all_answered &= h.shared->status.load().program_starved == 1;
    all_answered &= h.accepted(Command::program_segment(b));
    all_answered &= h.accepted(Command::program_commit(false));
    h.ticks(900);
    all_answered &= h.core->state() == CoreState::enabled;
    all_answered &= h.accepted(Command::make(CommandKind::program_begin));
    all_answered &= h.accepted(Command::program_segment(a));
    all_answered &= h.accepted(Command::program_segment(b));
    all_answered &= h.accepted(Command::make(CommandKind::program_commit));
    all_answered &= h.accepted(Command::make(CommandKind::program_start));
    h.ticks(300);
    // A strategy change during the program: the rest of it is checked, then blended in.
    all_answered &= h.accepted(Command::select_strategy(Strategy::min_euclidean, 0.0));
    h.ticks(50);
    all_answered &= h.accepted(Command::feed_override(0.5));
    h.ticks(100);
    all_answered &= h.accepted(Command::make(CommandKind::estop));
    h.ticks(800);
    all_answered &= h.accepted(Command::make(CommandKind::reset));
    all_answered &= h.accepted(Command::set_gains({2e5, 2e5, 1e3}, {1e3, 1e3, 5.0}));
    all_answered &= h.accepted(Command::make(CommandKind::enable));
    h.ticks(100, false);  // and the console goes quiet while holding
    all_answered &= h.accepted(Command::make(CommandKind::disable));
    all_answered &= h.accepted(Command::set_work_offset(2, kPaperStart));
    all_answered &= h.accepted(Command::select_work_offset(2));
    all_answered &= !h.accepted(Command::set_work_offset(9, kPaperStart));
    h.ticks(100);
    allocations = g_allocations.load();
  }
  stop = true;
  planner.join();
  EXPECT_TRUE(all_answered);
  EXPECT_EQ(allocations, 0) << "allocations on the loop's thread";
  EXPECT_GT(h.core->ticks(), 4000u);
}

// The Comedi backend's per-tick calls, against the simulated board (its comedilib functions
// and the plant behind them): reads, writes, enable and disable allocate nothing either.
TEST(AllocationFree, ComediBackendTicksAllocateNothing) {
  const MachineConfig config = load_machine_config(ARCHI_SOURCE_DIR "/resources/archi.toml");
  attach_simulated_board(config, Pose(config.homing.safe_pose[0], config.homing.safe_pose[1],
                                      config.homing.safe_pose[2]));
  ComediDrives drives(config.hardware, "simulated Comedi board");
  g_allocations = 0;
  double sum = 0.0;
  {
    Armed armed;
    for (int tick = 0; tick < 4000; ++tick) {
      if (tick % 1000 == 0) drives.set_enabled(tick % 2000 == 0);
      const DriveReadout in = drives.read();
      sum += in.position[0];
      drives.write(DriveForces::Constant(tick % 2 ? 20.0 : -20.0));
    }
  }
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace archi
