// The command gate alone, fed plain machine views: a command is refused, answered or admitted
// (now, or after its plan check) by what it says and the machine's state, with the reason and
// the words a client shows, before anything changes.
#include "command_gate.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "archi/trajectory/paper_move.hpp"
#include "archi/trajectory/path.hpp"

namespace archi {
namespace {

using Verdict = Admission::Verdict;

struct CommandGateTest : ::testing::Test {
  /// Enabled and holding at the paper's start, homed, no program, nothing pending.
  static MachineView holding() {
    MachineView m;
    m.state = CoreState::enabled;
    m.measured = m.hold = m.program_start = kPaperMoveStart;
    return m;
  }
  /// A fault latched, the drives off.
  static MachineView in_fault() {
    MachineView m = holding();
    m.state = CoreState::fault;
    m.fault = FaultCode::following_error;
    return m;
  }
  /// A checked program ready to start where the machine holds.
  static MachineView program_ready() {
    MachineView m = holding();
    m.program = ProgramState::ready;
    m.program_count = m.program_checked = 3;
    return m;
  }
  Admission admit(Command c, const MachineView& m) const {
    c.sequence = 7;
    c.checksum = command_checksum(c);
    return gate.admit(c, m);
  }
  static std::string text(const Admission& a) { return std::string(a.text.view()); }

  MachineConfig config;
  CoreSettings settings;
  CommandGate gate{config, settings};
  Command move = Command::move(kPaperMoveEnd, kPaperMoveDuration, kPaperMoveProfile);
};

TEST_F(CommandGateTest, AMoveIsCheckedFirstWhenHoldingAndRefusedInAnyOtherState) {
  EXPECT_EQ(admit(move, holding()).verdict, Verdict::check_plan);
  MachineView m = holding();
  m.state = CoreState::disabled;
  Admission a = admit(move, m);
  EXPECT_EQ(a.verdict, Verdict::refused);
  EXPECT_EQ(a.reason, RejectReason::wrong_state);
  EXPECT_EQ(text(a), "cannot move while disabled: enable first");
  for (const CoreState s : {CoreState::jogging, CoreState::moving, CoreState::stopping}) {
    m.state = s;
    a = admit(move, m);
    EXPECT_EQ(a.reason, RejectReason::wrong_state) << state_name(s);
    EXPECT_EQ(text(a), "cannot move while " + std::string(state_name(s)) +
                           ": wait until the machine is at rest");
  }
  m = holding();
  m.plan_pending = true;
  a = admit(move, m);
  EXPECT_EQ(a.reason, RejectReason::wrong_state);
  EXPECT_EQ(text(a), "another plan check is in progress");
}

TEST_F(CommandGateTest, ANaNTargetIsRefusedWithItsReasonWhateverTheState) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Command bad = Command::move(Pose(nan, -0.6, 0.0), kPaperMoveDuration, kPaperMoveProfile);
  for (const MachineView& m : {holding(), in_fault()}) {
    const Admission a = admit(bad, m);
    EXPECT_EQ(a.verdict, Verdict::refused);
    EXPECT_EQ(a.reason, RejectReason::not_finite) << "the fields are judged before the state";
    EXPECT_EQ(text(a), "move target or duration is NaN or infinite");
  }
}

TEST_F(CommandGateTest, ADamagedRecordOrAnotherProtocolVersionIsRefusedBeforeItsFields) {
  Command c = Command::make(CommandKind::ping);
  c.checksum = command_checksum(c) + 1;
  Admission a = gate.admit(c, holding());
  EXPECT_EQ(a.reason, RejectReason::corrupt_record);
  EXPECT_EQ(text(a),
            "checksum mismatch: the record was damaged or written by another build; send it again");
  MachineView m = holding();
  m.client_version = kProtocolVersion + 1;
  a = admit(move, m);
  EXPECT_EQ(a.reason, RejectReason::version_mismatch);
  EXPECT_NE(text(a).find("the client announced " + std::to_string(kProtocolVersion + 1)),
            std::string::npos)
      << text(a);
  EXPECT_EQ(admit(Command::make(CommandKind::ping), holding()).verdict, Verdict::answered);
}

TEST_F(CommandGateTest, InFaultProgramsMovesJogsEnableAndHomeAreRefusedUntilReset) {
  const std::string latched = "fault latched (following error): reset it first, at rest";
  MachineView m = program_ready();
  m.state = CoreState::fault;
  m.fault = FaultCode::following_error;
  for (const Command& c :
       {Command::make(CommandKind::program_start), move, Command::jog(PoseRate(0.01, 0, 0), 0.1),
        Command::make(CommandKind::enable), Command::make(CommandKind::home)}) {
    const Admission a = admit(c, m);
    EXPECT_EQ(a.verdict, Verdict::refused) << static_cast<int>(c.kind);
    EXPECT_EQ(a.reason, RejectReason::fault_latched) << static_cast<int>(c.kind);
    EXPECT_EQ(text(a), latched);
  }
  EXPECT_EQ(admit(Command::make(CommandKind::disable), m).verdict, Verdict::answered)
      << "the drives are off already";
  EXPECT_EQ(admit(Command::make(CommandKind::reset), m).verdict, Verdict::proceed);
  m.at_rest = false;
  const Admission moving = admit(Command::make(CommandKind::reset), m);
  EXPECT_EQ(moving.reason, RejectReason::not_at_rest);
  EXPECT_EQ(text(moving), "the machine is still moving: reset once it is at rest");
  m = holding();
  EXPECT_EQ(admit(Command::make(CommandKind::reset), m).verdict, Verdict::answered)
      << "no fault latched";
}

TEST_F(CommandGateTest, AStrategyChangeDuringAMoveWaitsForTheCheckOfTheRestOfIt) {
  MachineView m = holding();
  m.context.strategy = Strategy::min_infinity;
  const Command two_arm = Command::select_strategy(Strategy::two_arm, 40.0);
  EXPECT_EQ(admit(two_arm, m).verdict, Verdict::proceed) << "holding: at once";
  m.state = CoreState::jogging;
  EXPECT_EQ(admit(two_arm, m).verdict, Verdict::proceed) << "jogging: at once";
  m.state = CoreState::moving;
  EXPECT_EQ(admit(two_arm, m).verdict, Verdict::check_plan);
  const Admission same = admit(Command::select_strategy(Strategy::min_infinity, 40.0), m);
  EXPECT_EQ(same.verdict, Verdict::proceed) << "the preload means nothing to min-infinity";
  EXPECT_EQ(text(same), "(unchanged)");
  m.context.strategy = Strategy::two_arm;
  m.context.preload = 20.0;
  EXPECT_EQ(admit(two_arm, m).verdict, Verdict::check_plan) << "another preload, during a move";
  m.plan_pending = true;
  Admission a = admit(two_arm, m);
  EXPECT_EQ(a.reason, RejectReason::wrong_state);
  EXPECT_NE(text(a).find("a plan check is in progress"), std::string::npos) << text(a);
  m.plan_pending = false;
  m.state = CoreState::stopping;
  a = admit(two_arm, m);
  EXPECT_EQ(a.reason, RejectReason::wrong_state);
  EXPECT_NE(text(a).find("a controlled stop is in progress"), std::string::npos) << text(a);
}

TEST_F(CommandGateTest, AProgramStartsOnlyInTheContextAndAtThePoseItWasCheckedFor) {
  const Command start = Command::make(CommandKind::program_start);
  EXPECT_EQ(admit(start, program_ready()).verdict, Verdict::proceed);
  MachineView m = program_ready();
  m.context.kp[0] += 1.0;
  Admission a = admit(start, m);
  EXPECT_EQ(a.reason, RejectReason::program_invalid);
  EXPECT_EQ(text(a), "the gains changed since the program was checked: load it again");
  m = program_ready();
  m.context.holder = 43;
  EXPECT_EQ(text(admit(start, m)),
            "another client took the command channel since the program was checked: load it again");
  m = program_ready();
  m.hold = kPaperMoveStart + Pose(0.001, 0.0, 0.0);
  a = admit(start, m);
  EXPECT_EQ(a.reason, RejectReason::wrong_state);
  EXPECT_EQ(text(a),
            "the program starts at (950.0 mm, -500.0 mm, 90.00 deg), not where the machine holds: "
            "move there first");
  m = program_ready();
  m.program = ProgramState::loading;
  EXPECT_EQ(admit(start, m).reason, RejectReason::program_invalid);
}

TEST_F(CommandGateTest, BeforeHomingOnlySlowJogsAlongXAndHomeAreAdmitted) {
  MachineView m = holding();
  m.homed = false;
  m.home_wired = 0xF;
  Admission a = admit(move, m);
  EXPECT_EQ(a.reason, RejectReason::not_homed);
  EXPECT_EQ(admit(Command::jog(PoseRate(-0.01, 0.0, 0.0), 0.1), m).verdict, Verdict::proceed);
  a = admit(Command::jog(PoseRate(0.0, 0.01, 0.0), 0.1), m);
  EXPECT_EQ(a.reason, RejectReason::not_homed);
  EXPECT_EQ(text(a),
            "not homed: only drive-space jogs (x only, all drives together, at most 20 mm/s) and "
            "home are allowed");
  EXPECT_EQ(admit(Command::jog(PoseRate(0.03, 0.0, 0.0), 0.1), m).reason, RejectReason::not_homed);
  EXPECT_EQ(admit(Command::make(CommandKind::home), m).verdict, Verdict::proceed);
  m.homing = true;
  EXPECT_EQ(admit(move, m).reason, RejectReason::wrong_state) << "homing in progress";
  EXPECT_EQ(text(admit(Command::make(CommandKind::home), m)), "homing already in progress");
}

TEST_F(CommandGateTest, WhileShuttingDownOnlyEStopDisableAndPingAreAdmitted) {
  MachineView m = holding();
  m.shutting_down = true;
  EXPECT_EQ(admit(move, m).reason, RejectReason::shutting_down);
  EXPECT_EQ(admit(Command::make(CommandKind::enable), m).reason, RejectReason::shutting_down);
  EXPECT_EQ(admit(Command::make(CommandKind::estop), m).verdict, Verdict::proceed);
  EXPECT_EQ(admit(Command::make(CommandKind::disable), m).verdict, Verdict::proceed);
  EXPECT_EQ(admit(Command::make(CommandKind::ping), m).verdict, Verdict::answered);
}

TEST_F(CommandGateTest, EnableIsRefusedWithADriveFaultOrWithoutAPoseInTheWorkspace) {
  MachineView m = holding();
  m.state = CoreState::disabled;
  const Command enable = Command::make(CommandKind::enable);
  EXPECT_EQ(admit(enable, m).verdict, Verdict::proceed);
  m.drives_ok = false;
  m.drive_faults = 4;
  EXPECT_EQ(text(admit(enable, m)),
            "the drives report a fault (bits 4): clear it at the drives before enabling");
  m.drives_ok = true;
  m.measured = Pose(3.0, -0.5, 0.0);
  EXPECT_EQ(admit(enable, m).reason, RejectReason::workspace);
  m.pose_valid = false;
  EXPECT_EQ(text(admit(enable, m)), "no pose from the encoders: check the drives before enabling");
  EXPECT_EQ(admit(enable, holding()).verdict, Verdict::answered) << "drives already enabled";
}

TEST_F(CommandGateTest, ProgramSegmentsAreRefusedOnceTheQueueIsFull) {
  MachineView m = holding();
  m.program = ProgramState::loading;
  const Command segment =
      Command::program_segment(line_segment(kPaperMoveStart, kPaperMoveEnd, 1.0));
  m.program_free_slots = 1;
  EXPECT_EQ(admit(segment, m).verdict, Verdict::proceed);
  m.program_free_slots = 0;
  const Admission a = admit(segment, m);
  EXPECT_EQ(a.reason, RejectReason::program_invalid);
  EXPECT_EQ(text(a),
            "the core's program queue is full (8192 segments): send more as the running segment "
            "frees slots");
  m.program_free_slots = 1;  // the running segment freed a slot
  EXPECT_EQ(admit(segment, m).verdict, Verdict::proceed);
  m.plan_pending = true;
  EXPECT_EQ(admit(segment, m).reason, RejectReason::program_invalid) << "being checked";
}

}  // namespace
}  // namespace archi
