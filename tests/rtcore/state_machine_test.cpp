// The core's states and stops alone: where each stop ends, which fault a new one replaces,
// what a stop asks of the motion under way, the reset and the shutdown, fed plain transitions.
#include "state_machine.hpp"

#include <gtest/gtest.h>

#include <string>

namespace archi {
namespace {

using Interrupt = StateMachine::Interrupt;

constexpr double kNow = 2.5;  ///< s, core time

struct StateMachineTest : ::testing::Test {
  StateMachine states;

  StateMachine moving() {
    StateMachine m;
    m.enable();
    m.motion_started();
    return m;
  }
  std::string status_fault_text() const {
    StatusSnapshot st{};
    states.fill_status(st);
    return std::string(st.fault_message());
  }
};

TEST_F(StateMachineTest, ItStartsDisabledWithTheDrivesOffAndEnableHolds) {
  EXPECT_EQ(states.state(), CoreState::disabled);
  EXPECT_FALSE(states.drives_enabled());
  states.enable();
  EXPECT_EQ(states.state(), CoreState::enabled);
  EXPECT_TRUE(states.drives_enabled());
  states.jog_started();
  EXPECT_EQ(states.state(), CoreState::jogging);
  states.motion_ended();
  EXPECT_EQ(states.state(), CoreState::enabled);
  states.disable();
  EXPECT_EQ(states.state(), CoreState::disabled);
  EXPECT_FALSE(states.drives_enabled());
}

TEST_F(StateMachineTest, AStopAsksTheMotionUnderWayToDecelerateAndRecordsWhyAndWhen) {
  states = moving();
  EXPECT_EQ(states.begin_stop(StopReason::shutdown, FaultCode::none, {}, kNow), Interrupt::motion);
  EXPECT_EQ(states.state(), CoreState::stopping);
  EXPECT_EQ(states.stop_reason(), StopReason::shutdown);
  EXPECT_EQ(states.stop_started(), kNow);
  EXPECT_TRUE(states.drives_enabled()) << "the drives stay on while the stop decelerates";
  EXPECT_EQ(states.fault(), FaultCode::none);

  states = StateMachine{};
  states.enable();
  states.jog_started();
  EXPECT_EQ(states.begin_stop(StopReason::estop, FaultCode::estop, "operator", kNow),
            Interrupt::jog);
  EXPECT_EQ(states.fault(), FaultCode::estop) << "an e-stop latches when it starts";
  EXPECT_EQ(states.fault_text(), "operator");

  states = StateMachine{};
  states.enable();
  EXPECT_EQ(states.begin_stop(StopReason::shutdown, FaultCode::none, {}, kNow), Interrupt::nothing)
      << "holding: nothing to decelerate, the stop waits for rest";
  EXPECT_EQ(states.state(), CoreState::stopping);
}

TEST_F(StateMachineTest, WithTheDrivesOffAStopOnlyLatchesItsFault) {
  EXPECT_EQ(states.begin_stop(StopReason::shutdown, FaultCode::none, {}, kNow), Interrupt::nothing);
  EXPECT_EQ(states.state(), CoreState::disabled);
  EXPECT_EQ(states.begin_stop(StopReason::estop, FaultCode::estop, "operator", kNow),
            Interrupt::nothing);
  EXPECT_EQ(states.state(), CoreState::fault);
  EXPECT_EQ(states.stop_reason(), StopReason::none);
}

TEST_F(StateMachineTest, AProgramStopEndsHoldingAnyOtherStopWithTheDrivesOff) {
  states = moving();
  states.begin_stop(StopReason::program_stop, FaultCode::none, {}, kNow);
  EXPECT_TRUE(states.finish_stop()) << "a program stop ends holding";
  EXPECT_EQ(states.state(), CoreState::enabled);
  EXPECT_TRUE(states.drives_enabled());
  EXPECT_EQ(states.stop_reason(), StopReason::none);

  states = moving();
  states.begin_stop(StopReason::shutdown, FaultCode::none, {}, kNow);
  EXPECT_FALSE(states.finish_stop());
  EXPECT_EQ(states.state(), CoreState::disabled);
  EXPECT_FALSE(states.drives_enabled());

  states = moving();
  states.begin_stop(StopReason::console_lost, FaultCode::console_lost, "no heartbeat", kNow);
  EXPECT_FALSE(states.finish_stop());
  EXPECT_EQ(states.state(), CoreState::fault) << "a latching stop ends in its fault";
}

TEST_F(StateMachineTest, AStopDuringAProgramStopTakesItOverAndEndsWithTheDrivesOff) {
  states = moving();
  states.begin_stop(StopReason::program_stop, FaultCode::none, {}, kNow);
  EXPECT_EQ(states.begin_stop(StopReason::estop, FaultCode::estop, "operator", kNow + 1.0),
            Interrupt::nothing);
  EXPECT_EQ(states.stop_reason(), StopReason::estop);
  EXPECT_EQ(states.stop_started(), kNow) << "the stop under way goes on: its timeout with it";
  EXPECT_FALSE(states.finish_stop());
  EXPECT_EQ(states.state(), CoreState::fault);

  states = moving();
  states.begin_stop(StopReason::shutdown, FaultCode::none, {}, kNow);
  states.begin_stop(StopReason::program_stop, FaultCode::none, {}, kNow);
  EXPECT_EQ(states.stop_reason(), StopReason::shutdown) << "a program stop ends no other stop";
}

TEST_F(StateMachineTest, AStopDuringAnotherThatEndsWithTheDrivesOffChangesNothing) {
  states = moving();
  states.begin_stop(StopReason::console_lost, FaultCode::console_lost, "no heartbeat", kNow);
  states.begin_stop(StopReason::shutdown, FaultCode::none, {}, kNow + 0.5);
  EXPECT_EQ(states.stop_reason(), StopReason::console_lost);
  EXPECT_EQ(states.stop_started(), kNow);
}

TEST_F(StateMachineTest, TheFirstFaultOfAStopIsTheOneKept) {
  states = moving();
  states.begin_stop(StopReason::loop_stalled, FaultCode::loop_stalled, "stalled", kNow);
  states.begin_stop(StopReason::estop, FaultCode::estop, "operator", kNow);
  EXPECT_EQ(states.fault(), FaultCode::loop_stalled);
  EXPECT_EQ(states.fault_text(), "stalled");
}

TEST_F(StateMachineTest, AHardFaultReplacesAStopsFaultButNotAnotherHardOne) {
  states = moving();
  states.begin_stop(StopReason::console_lost, FaultCode::console_lost, "no heartbeat", kNow);
  states.latch(FaultCode::following_error, "following error 3 mm");
  EXPECT_EQ(states.fault(), FaultCode::following_error) << "what cut the drives is said";
  EXPECT_EQ(states.state(), CoreState::fault);
  EXPECT_FALSE(states.drives_enabled());
  EXPECT_EQ(states.stop_reason(), StopReason::none);
  states.latch(FaultCode::workspace, "outside");
  EXPECT_EQ(states.fault(), FaultCode::following_error) << "the first hard fault stays";
  EXPECT_EQ(status_fault_text(), "following error 3 mm");
}

TEST_F(StateMachineTest, AHardFaultDuringADegradedStopReplacesItsDriveFault) {
  states = moving();
  states.begin_stop(StopReason::degraded, FaultCode::drive_fault, "degraded stop", kNow);
  states.retell_fault("degraded stop: at rest");
  EXPECT_EQ(states.fault_text(), "degraded stop: at rest");
  states.latch(FaultCode::drive_fault, "a second drive failed: drives cut");
  EXPECT_EQ(states.fault_text(), "a second drive failed: drives cut");
  states.latch(FaultCode::workspace, "outside");
  EXPECT_EQ(states.fault_text(), "a second drive failed: drives cut")
      << "once the degraded stop is cut, its drive fault is a hard one";
}

TEST_F(StateMachineTest, ResetClearsTheFaultAndSaysWhichItWas) {
  states = moving();
  states.latch(FaultCode::workspace, "outside");
  MessageText t;
  states.reset(t);
  EXPECT_EQ(t.view(), "fault cleared (workspace); drives off: enable to continue");
  EXPECT_EQ(states.fault(), FaultCode::none);
  EXPECT_EQ(states.state(), CoreState::disabled);
  EXPECT_EQ(states.fault_text(), "");
  EXPECT_EQ(status_fault_text(), "") << "no fault, no text";
}

TEST_F(StateMachineTest, AStopIsOverdueOnlyPastItsTimeout) {
  states = moving();
  states.begin_stop(StopReason::shutdown, FaultCode::none, {}, kNow);
  EXPECT_FALSE(states.stop_overdue(kNow + 1.0, 1.0));
  EXPECT_TRUE(states.stop_overdue(kNow + 1.001, 1.0));
}

TEST_F(StateMachineTest, TheShutdownBeginsOnceAndIsCompleteWithTheDrivesOffAfterItsStop) {
  states = moving();
  EXPECT_TRUE(states.begin_shutdown());
  EXPECT_FALSE(states.begin_shutdown());
  states.begin_stop(StopReason::shutdown, FaultCode::none, {}, kNow);
  EXPECT_FALSE(states.shutdown_complete());
  states.finish_stop();
  EXPECT_TRUE(states.shutdown_complete());

  StateMachine faulted = moving();
  faulted.latch(FaultCode::workspace, "outside");
  faulted.shut_down();
  EXPECT_EQ(faulted.state(), CoreState::fault) << "a latched fault outlives the shutdown";
  StateMachine held = moving();
  held.shut_down();
  EXPECT_EQ(held.state(), CoreState::disabled);
  EXPECT_FALSE(held.drives_enabled());
}

}  // namespace
}  // namespace archi
