// The Comedi backend end to end: real archi-rtcore processes with --plant comedi-sim (the
// backend's comedilib calls answered by the simulated board, rtcore/comedi/sim_board.hpp).
// What each core says it drives, homing, the paper's move against --plant sim, every injected
// board fault with its reaction counted in ticks, and [hardware] errors that keep the core from
// starting. Each test prints what it measured ("[measured] ...") for the README's fault
// matrix; nothing asserts wall-clock speed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "process_harness.hpp"
#include "sim_board_files.hpp"

namespace archi {
namespace {

using namespace std::chrono_literals;
using test::BoardState;
using test::collect;
using test::connect_when_up;
using test::ctl;
using test::holding;
using test::kEnd;
using test::kStart;
using test::SimBoard;
using test::unique_shm_name;
using test::wait_status;

std::string default_config() { return ARCHI_SOURCE_DIR "/resources/archi.toml"; }

std::unique_ptr<test::Process> start_comedi_sim(const std::string& shm,
                                                std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--shm-name", shm,        "--plant",
                                "comedi-sim", "--config", default_config()};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<test::Process>(test::binary("archi-rtcore"), args);
}

bool drives_on(const TelemetrySample& s) { return (s.flags & kDrivesEnabled) != 0; }

// ------------------------------------------------------------------ homing ---

/// The largest gap between the core's drive positions and the simulated board's carriages, once
/// the core holds: its latest telemetry sample against the board some ticks later. Infinite
/// (with the failure added) when either does not answer.
double position_gap_to_the_board(CoreClient& watcher, SimBoard& board) {
  watcher.skip_telemetry();
  const auto samples =
      collect(watcher, 2000ms, [n = 0](const TelemetrySample&) mutable { return ++n > 20; });
  if (samples.empty()) {
    ADD_FAILURE() << "no telemetry from the core";
    return std::numeric_limits<double>::infinity();
  }
  const TelemetrySample& last = samples.back();
  if (!test::wait_until(2s, [&] { return board.state().board_tick > last.tick + 20; })) {
    ADD_FAILURE() << "the simulated board did not advance 20 ticks";
    return std::numeric_limits<double>::infinity();
  }
  const BoardState b = board.state();
  double worst = 0.0;
  for (std::size_t i = 0; i < 4; ++i)
    worst = std::max(worst, std::abs(last.drive_position[i] - b.q[i]));
  return worst;
}

TEST(ComediSim, StartsNotHomedRefusesMotionThenHomingFindsTheSwitches) {
  SimBoard board;
  const std::string shm = unique_shm_name();
  // The machine stands 10 mm in +x of the park pose the encoders' offsets assume.
  auto core_process = start_comedi_sim(shm, {"--start-pose", "0.96,-0.5,90"});
  CoreClient core = connect_when_up(shm);
  StatusSnapshot st = core.status();
  EXPECT_EQ(st.plant_name(), "simulated Comedi board");
  EXPECT_FALSE(st.homed);
  EXPECT_NEAR(st.pose[0], 0.95, 1e-4) << "before homing the pose is the assumed park pose";

  ASSERT_TRUE(core.enable().accepted);
  ASSERT_TRUE(wait_status(core, 5s, holding));
  CommandReply r = core.move_to(kEnd, 3.0, Profile::sine_ramp);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, RejectReason::not_homed) << r.message();
  r = core.jog(PoseRate(0.0, 0.01, 0.0));
  EXPECT_EQ(r.reason, RejectReason::not_homed) << "a Cartesian jog before homing: " << r.message();
  r = core.jog(PoseRate(0.05, 0.0, 0.0));
  EXPECT_EQ(r.reason, RejectReason::not_homed)
      << "a drive-space jog faster than homing.jog_speed_mps";
  r = core.jog(PoseRate(0.01, 0.0, 0.0));
  EXPECT_TRUE(r.accepted) << "a slow drive-space jog: " << r.message();
  core.jog(PoseRate::Zero());
  ASSERT_TRUE(wait_status(core, 5s, holding));
  core.detach(Detach::let_motion_finish);

  const auto [rc, out] = ctl(shm, {"home"});
  ASSERT_EQ(rc, 0) << out;
  CoreClient watcher = connect_when_up(shm);
  st = watcher.status();
  EXPECT_TRUE(st.homed) << st.homing_message();
  EXPECT_EQ(st.homing, 0);
  // At the safe pose, as the core measures it and as the board's carriages truly stand.
  ASSERT_TRUE(wait_status(watcher, 5s, holding));
  EXPECT_NEAR(st.pose[0], 0.95, 1e-4);
  EXPECT_NEAR(st.pose[1], -0.5, 1e-4);
  const double worst = position_gap_to_the_board(watcher, board);
  // The switch edges are taken on the tick they are seen: at 20 mm/s one tick is 10 µm.
  EXPECT_LT(worst, 2.5e-5) << "the core's drive positions after homing vs the board's carriages";
  std::cout << "[measured] homing from 10 mm off the park pose: drive positions within "
            << worst * 1e6 << " um of the carriages; " << out;

  // Homed: the paper's move is accepted now.
  const auto [rc2, out2] = ctl(shm, {"move", "--to", "1.35,-0.65,0", "--duration", "3"});
  EXPECT_EQ(rc2, 0) << out2;
}

TEST(ComediSim, HomingWithIndexPulsesTakesTheFirstIndexAfterTheSwitch) {
  SimBoard board;
  const std::string file = "/tmp/archi-comedi-index-" + std::to_string(getpid()) + ".toml";
  // Index wired: the board puts each switch's edge 0.5 mm before the reference, the index at it.
  std::ofstream(file) << "[hardware.inputs]\nindex_pulse = [21, 22, 23, 24]\n";
  const std::string shm = unique_shm_name();
  test::Process core_process(test::binary("archi-rtcore"),
                             {"--shm-name", shm, "--plant", "comedi-sim", "--config", file,
                              "--start-pose", "0.955,-0.5,90"});
  {
    CoreClient core = connect_when_up(shm);
    ASSERT_TRUE(core.enable().accepted);
    ASSERT_TRUE(wait_status(core, 5s, holding));
    core.detach(Detach::let_motion_finish);
  }
  const auto [rc, out] = ctl(shm, {"home"});
  std::remove(file.c_str());
  ASSERT_EQ(rc, 0) << out;
  CoreClient watcher = connect_when_up(shm);
  ASSERT_TRUE(wait_status(watcher, 5s, holding));
  const double worst = position_gap_to_the_board(watcher, board);
  // The switch edge alone would leave every drive 0.5 mm off; at 20 mm/s a tick is 10 µm.
  EXPECT_LT(worst, 2.5e-5);
  std::cout << "[measured] homing on index pulses: drive positions within " << worst * 1e6
            << " um of the carriages\n";
}

TEST(ComediSim, SimulatedPlantNeedsNoHomingAndSaysSo) {
  const std::string shm = unique_shm_name();
  auto core_process = test::start_core(shm);
  CoreClient core = connect_when_up(shm);
  const StatusSnapshot st = core.status();
  EXPECT_TRUE(st.homed);
  EXPECT_EQ(st.plant_name(), "simulated plant");
  ASSERT_TRUE(core.enable().accepted);
  const CommandReply r = core.home();
  EXPECT_TRUE(r.accepted) << r.message();
}

// ------------------------------------------------------------- the plant ---

/// What `archi-ctl status` says of the plant, in words and in its JSON.
std::pair<std::string, std::string> ctl_plant(const std::string& shm) {
  auto [rc, out] = ctl(shm, {"status"});
  EXPECT_EQ(rc, 0) << out;
  const std::size_t at = out.find("plant       ");
  const std::string line = at == std::string::npos ? out : out.substr(at, out.find('\n', at) - at);
  std::tie(rc, out) = ctl(shm, {"status", "--json"});
  EXPECT_EQ(rc, 0) << out;
  return {line, nlohmann::json::parse(out).at("plant_kind").get<std::string>()};
}

TEST(ComediSim, TheStatusSaysWhatEachCoreDrivesAndArchiCtlShowsIt) {
  const std::string sim_shm = unique_shm_name();
  auto sim = test::start_core(sim_shm);
  EXPECT_EQ(connect_when_up(sim_shm).status().plant_kind, PlantKind::simulated);
  const auto [sim_line, sim_json] = ctl_plant(sim_shm);
  EXPECT_EQ(sim_line, "plant       simulated: simulated plant");
  EXPECT_EQ(sim_json, "simulated");

  SimBoard board;
  const std::string board_shm = unique_shm_name();
  auto on_board = start_comedi_sim(board_shm);
  EXPECT_EQ(connect_when_up(board_shm).status().plant_kind, PlantKind::simulated_board);
  const auto [board_line, board_json] = ctl_plant(board_shm);
  EXPECT_EQ(board_line, "plant       simulated board: simulated Comedi board");
  EXPECT_EQ(board_json, "simulated board");
}

TEST(ComediSim, StopSignalDuringAMoveStopsAlongThePathAndLeavesTheAmplifiersOff) {
  SimBoard board;
  const std::string shm = unique_shm_name();
  auto core_process = start_comedi_sim(shm);
  {
    CoreClient core = connect_when_up(shm);
    ASSERT_TRUE(core.enable().accepted);
    ASSERT_TRUE(wait_status(core, 5s, holding));
    core.detach(Detach::let_motion_finish);
  }
  ASSERT_EQ(ctl(shm, {"home"}).first, 0);
  ASSERT_EQ(ctl(shm, {"move", "--to", "1.35,-0.65,0", "--duration", "3", "--no-wait"}).first, 0);
  CoreClient watcher = connect_when_up(shm);
  ASSERT_TRUE(wait_status(watcher, 5s, [](const StatusSnapshot& s) {
    return s.state == CoreState::moving && test::speed(s) > 0.1;
  }));
  EXPECT_EQ(board.state().enable, 1);
  core_process->kill(SIGTERM);
  const std::optional<int> rc = core_process->wait(20s);
  ASSERT_TRUE(rc.has_value()) << "the core did not exit after SIGTERM";
  EXPECT_EQ(*rc, 0) << core_process->output();
  EXPECT_NE(core_process->output().find("controlled stop done: drives off"), std::string::npos)
      << core_process->output();
  // The backend's last write (its destructor) left the amplifiers unpowered.
  const BoardState b = board.state();
  EXPECT_EQ(b.enable, 0);
  std::cout << "[measured] SIGTERM mid-move on comedi-sim: exit " << *rc << ", board amplifiers "
            << (b.enable ? "ON" : "off") << " at board tick " << b.board_tick << "\n";
}

// ----------------------------------------------------------------- spindle ---

TEST(ComediSim, AnM3ProgramTurnsTheSpindleOutputOnWhileItRunsAndOffAtItsEnd) {
  SimBoard board;
  const std::string file = "/tmp/archi-comedi-spindle-" + std::to_string(getpid()) + ".toml";
  std::ofstream(file) << "[hardware.outputs]\nspindle = 2\n";
  const std::string shm = unique_shm_name();
  test::Process core_process(test::binary("archi-rtcore"),
                             {"--shm-name", shm, "--plant", "comedi-sim", "--config", file});
  {
    CoreClient core = connect_when_up(shm);
    ASSERT_TRUE(core.enable().accepted);
    ASSERT_TRUE(wait_status(core, 5s, holding));
    core.detach(Detach::let_motion_finish);
  }
  ASSERT_EQ(ctl(shm, {"home"}).first, 0);
  std::remove(file.c_str());
  CoreClient core = connect_when_up(shm);
  ASSERT_TRUE(wait_status(core, 10s, holding));
  EXPECT_EQ(board.state().spindle, 0) << "off at rest";
  // What the planner makes of "M3 S12000 / G1 X+20 / G1 X-20 / M2": two segments with M3.
  const Pose here = from_wire(core.status().setpoint);
  Segment out, back;
  out.start = here;
  out.end = here + Pose(0.02, 0.0, 0.0);
  out.duration = 1.0;
  out.spindle = Spindle::clockwise;
  out.spindle_rpm = 12000.0;
  out.source_line = 2;
  back = out;
  back.start = out.end;
  back.end = here;
  back.source_line = 3;
  const Segment program[] = {out, back};
  const CommandReply loaded = core.send_program(program);
  ASSERT_TRUE(loaded.accepted) << loaded.message();
  const CommandReply started = core.start_program();
  ASSERT_TRUE(started.accepted) << started.message();
  ASSERT_TRUE(wait_status(core, 2s, [](const StatusSnapshot& s) { return s.spindle_on; }));
  EXPECT_EQ(core.status().spindle_rpm, 12000.0);
  EXPECT_TRUE(test::wait_until(
      1s, [&] { return board.state().spindle == 1; }, [&] { core.heartbeat(); }))
      << "the board's spindle line is on while the program runs";
  EXPECT_EQ(core.status().state, CoreState::moving);
  ASSERT_TRUE(wait_status(core, 5s, [](const StatusSnapshot& s) {
    return s.state == CoreState::enabled && s.program == ProgramState::ready;
  }));
  EXPECT_FALSE(core.status().spindle_on);
  EXPECT_TRUE(test::wait_until(
      1s, [&] { return board.state().spindle == 0; }, [&] { core.heartbeat(); }))
      << "and off once it has ended";
  EXPECT_EQ(board.state().enable, 1) << "the drives still hold";
}

// ---------------------------------------------------- force ratios vs sim ---

/// Peak |commanded force| per drive over the paper's move (0.6 s) from `core`, which holds at
/// the paper's start pose.
std::array<double, 4> paper_move_peaks(CoreClient& core) {
  core.skip_telemetry();
  const CommandReply r = core.move_to(kEnd, 0.6, Profile::sine_ramp);
  EXPECT_TRUE(r.accepted) << r.message();
  int after = 0;
  bool moved = false;
  const auto samples = collect(core, 20000ms, [&](const TelemetrySample& s) {
    moved = moved || s.state == CoreState::moving;
    return moved && s.state != CoreState::moving && ++after > 50;
  });
  std::array<double, 4> peak{};
  std::size_t moving = 0;
  for (const auto& s : samples) {
    if (s.state != CoreState::moving) continue;
    ++moving;
    for (std::size_t i = 0; i < 4; ++i) peak[i] = std::max(peak[i], std::abs(s.drive_force[i]));
  }
  EXPECT_GT(moving, 1000u);
  EXPECT_EQ(samples.back().fault, FaultCode::none) << "the move faulted";
  return peak;
}

TEST(ComediSim, PaperMoveGivesTheForceRatiosOfTheSimulatedPlant) {
  std::array<double, 4> sim{}, board_cmd{};
  {
    const std::string shm = unique_shm_name();
    auto core_process = test::start_core(shm);
    CoreClient core = connect_when_up(shm);
    ASSERT_TRUE(core.enable().accepted);
    ASSERT_TRUE(wait_status(core, 5s, holding));
    sim = paper_move_peaks(core);
  }
  SimBoard board;
  BoardState before{}, after{};
  {
    const std::string shm = unique_shm_name();
    auto core_process = start_comedi_sim(shm);
    {
      CoreClient core = connect_when_up(shm);
      ASSERT_TRUE(core.enable().accepted);
      ASSERT_TRUE(wait_status(core, 5s, holding));
      core.detach(Detach::let_motion_finish);
    }
    const auto [rc, out] = ctl(shm, {"home"});
    ASSERT_EQ(rc, 0) << out;
    CoreClient core = connect_when_up(shm);
    ASSERT_TRUE(wait_status(core, 5s, holding));
    before = board.state();
    board_cmd = paper_move_peaks(core);
    ASSERT_TRUE(
        test::wait_until(2s, [&] { return board.state().board_tick > before.board_tick + 2000; }));
    after = board.state();
  }
  std::cout << "[measured] paper move (0.6 s) peak |F| per drive, sim vs comedi-sim commanded vs "
               "comedi-sim amplifier output (N):";
  for (std::size_t i = 0; i < 4; ++i) {
    std::cout << " drive " << i + 1 << " " << sim[i] << " / " << board_cmd[i] << " / "
              << after.force_peak[i] << ";";
    EXPECT_NEAR(board_cmd[i] / sim[i], 1.0, 0.03) << "commanded, drive " << i + 1;
    // What the amplifiers made of the volts (the board's plant, through force constant and DAC).
    EXPECT_NEAR(after.force_peak[i] / sim[i], 1.0, 0.03) << "amplifier output, drive " << i + 1;
  }
  std::cout << "\n";
  // The ratios between the drives, the distribution's signature.
  for (std::size_t i = 1; i < 4; ++i)
    EXPECT_NEAR((board_cmd[i] / board_cmd[0]) / (sim[i] / sim[0]), 1.0, 0.03);
}

// ------------------------------------------------------------ fault matrix ---

struct Reaction {
  std::uint64_t ticks =
      0;  ///< from the tick that read the fault to the first with drives off and a fault
  FaultCode fault = FaultCode::none;
  std::string text;
};

/// Holding on the simulated board, injects `control` and counts the ticks to the latched fault
/// with the drives off.
Reaction inject_while_holding(SimBoard& board, CoreClient& core, const std::string& control) {
  EXPECT_TRUE(core.enable().accepted);
  EXPECT_TRUE(wait_status(core, 5s, holding));
  core.skip_telemetry();
  const std::uint64_t applied_before = board.state().applied_tick;
  board.inject(control);
  const auto samples = collect(core, 10000ms, [](const TelemetrySample& s) {
    return s.fault != FaultCode::none && !drives_on(s);
  });
  Reaction r;
  EXPECT_FALSE(samples.empty());
  if (samples.empty()) return r;
  const TelemetrySample& hit = samples.back();
  EXPECT_NE(hit.fault, FaultCode::none) << "no fault latched after '" << control << "'";
  EXPECT_FALSE(drives_on(hit));
  BoardState b;
  EXPECT_TRUE(test::wait_until(3s, [&] {
    b = board.state();
    return b.applied_tick != applied_before && b.board_tick > hit.tick + 2;
  }));
  // The core's tick k reads the control when the board has counted k + 1 writes.
  const std::uint64_t read_tick = b.applied_tick - 1;
  EXPECT_GE(hit.tick, read_tick);
  r.ticks = hit.tick - read_tick;
  r.fault = hit.fault;
  r.text = std::string(core.status().fault_message());
  std::cout << "[measured] " << control << ": " << fault_name(r.fault) << " latched, drives off, "
            << r.ticks << " tick(s) after the board applied it; '" << r.text
            << "'; board amplifiers " << (b.enable ? "ON" : "off") << ", e-stop chain "
            << (b.chain ? "closed" : "OPEN") << "\n";
  EXPECT_EQ(b.enable, 0) << "the board's amplifiers are still powered";
  return r;
}

class ComediSimFault : public ::testing::Test {
 protected:
  void SetUp() override {
    shm_ = unique_shm_name();
    process_ = start_comedi_sim(shm_);
    core_.emplace(connect_when_up(shm_));
  }
  void TearDown() override {
    core_.reset();
    process_.reset();
  }
  SimBoard board_;
  std::string shm_;
  std::unique_ptr<test::Process> process_;
  std::optional<CoreClient> core_;
};

TEST_F(ComediSimFault, AmplifierFaultLatchesDriveFaultInTheSameTickAndBlocksEnable) {
  const Reaction r = inject_while_holding(board_, *core_, "amplifier_fault=2");
  EXPECT_EQ(r.fault, FaultCode::drive_fault);
  EXPECT_EQ(r.ticks, 0u);
  EXPECT_NE(r.text.find("bits 2"), std::string::npos) << r.text;  // bit 1: drive 2's amplifier
  // The amplifier still reports its fault: reset clears the latch, enable stays refused.
  ASSERT_TRUE(
      wait_status(*core_, 5s, [](const StatusSnapshot& s) { return test::speed(s) < 0.005; }));
  EXPECT_TRUE(core_->reset().accepted);
  EXPECT_FALSE(core_->enable().accepted);
  board_.inject("");
  ASSERT_TRUE(
      wait_status(*core_, 5s, [&](const StatusSnapshot&) { return core_->enable().accepted; }));
}

TEST_F(ComediSimFault, LimitSwitchLatchesDriveFaultInTheSameTick) {
  const Reaction r = inject_while_holding(board_, *core_, "limit_switch=3");
  EXPECT_EQ(r.fault, FaultCode::drive_fault);
  EXPECT_EQ(r.ticks, 0u);
  EXPECT_NE(r.text.find("bits 64"), std::string::npos) << r.text;  // bit 6: drive 3's limit
}

TEST_F(ComediSimFault, EstopChainOpenedLatchesAnEstopInTheSameTick) {
  const Reaction r = inject_while_holding(board_, *core_, "estop_open=1");
  EXPECT_EQ(r.fault, FaultCode::estop);
  EXPECT_EQ(r.ticks, 0u);
  // While the chain is open a reset does not hold: the e-stop latches again.
  ASSERT_TRUE(
      wait_status(*core_, 5s, [](const StatusSnapshot& s) { return test::speed(s) < 0.005; }));
  core_->reset();
  ASSERT_TRUE(test::status_republished(*core_, core_->status().tick));
  EXPECT_EQ(core_->status().fault, FaultCode::estop);
  EXPECT_FALSE(core_->enable().accepted);
}

TEST_F(ComediSimFault, EncoderGlitchLatchesAFaultWithinFourTicks) {
  // 20 000 counts = 20 mm on drive 1 in one tick.
  const Reaction r = inject_while_holding(board_, *core_, "encoder_glitch=1:20000");
  EXPECT_NE(r.fault, FaultCode::none);
  EXPECT_LE(r.ticks, 4u);
}

TEST_F(ComediSimFault, FailingComedilibCallLatchesDriveFaultAndTheChargePumpDropsTheAmplifiers) {
  const Reaction r = inject_while_holding(board_, *core_, "fail_calls=1");
  EXPECT_EQ(r.fault, FaultCode::drive_fault);
  EXPECT_LE(r.ticks, 1u);
  EXPECT_NE(r.text.find("bits 512"), std::string::npos) << r.text;  // bit 9: the read failed
}

TEST_F(ComediSimFault, StuckChargePumpOpensTheChainAndLatchesAnEstop) {
  const Reaction r = inject_while_holding(board_, *core_, "charge_pump_stuck=1");
  EXPECT_EQ(r.fault, FaultCode::estop);
  EXPECT_LE(r.ticks,
            static_cast<std::uint64_t>(3 + 1));  // kChargePumpTicks writes, then the next read
}

// ------------------------------------------------------- [hardware] errors ---

/// Starts comedi-sim with `hardware` as the whole configuration file; its exit code and output.
std::pair<int, std::string> start_with(const std::string& hardware) {
  SimBoard board;
  const std::string file = "/tmp/archi-comedi-config-" + std::to_string(getpid()) + ".toml";
  std::ofstream(file) << hardware;
  const std::string shm = unique_shm_name();
  test::Process p(test::binary("archi-rtcore"),
                  {"--shm-name", shm, "--plant", "comedi-sim", "--config", file});
  const std::optional<int> rc = p.wait(30s);
  std::remove(file.c_str());
  return {rc.value_or(-1), p.output()};
}

TEST(ComediSimConfig, WrongSubdeviceMissingChannelOrBadDeviceKeepTheCoreFromStarting) {
  struct Case {
    const char* toml;
    const char* key;
  };
  const Case cases[] = {
      {"[hardware.force]\nsubdevice = 2\n", "hardware.force.subdevice = 2"},
      {"[hardware.force]\nchannel = [0, 1, 2, 7]\n", "hardware.force.channel[4] = 7"},
      {"[hardware.encoder]\ndevice = \"/dev/comedi9\"\n",
       "hardware.encoder.device = \"/dev/comedi9\""},
      {"[hardware.encoder]\nsubdevice = [0, 1, 8, 3]\n", "hardware.encoder.subdevice[3] = 8"},
      {"[hardware.inputs]\nhome_switch = [16, 17, 18, 40]\n",
       "hardware.inputs.home_switch[4] = 40"},
      {"[hardware.outputs]\nsubdevice = 1\n", "hardware.outputs.subdevice = 1"},
      {"[hardware.force]\nrange = 3\n", "hardware.force.range = 3"},
      {"[hardware.force]\nnewtons_per_volt = [75, 75, 50, 75]\n",
       "hardware.force.newtons_per_volt[3]"},
      {"[hardware.force]\npolarity = [1, 0, 1, 1]\n", "hardware.force.polarity"},
      {"[hardware.force]\nbogus = 1\n", "hardware.force.bogus"},
  };
  for (const Case& c : cases) {
    const auto [rc, out] = start_with(c.toml);
    EXPECT_NE(rc, 0) << c.toml;
    EXPECT_NE(rc, -1) << "still running: " << c.toml;
    EXPECT_NE(out.find(c.key), std::string::npos) << "expected '" << c.key << "' in: " << out;
    std::cout << "[measured] " << c.key << " -> exit " << rc << ": "
              << out.substr(out.rfind("archi-rtcore: ") == std::string::npos
                                ? 0
                                : out.rfind("archi-rtcore: "));
  }
}

}  // namespace
}  // namespace archi
