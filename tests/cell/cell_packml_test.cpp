// The batch's PackML state machine: which commands each state takes, and where the acting states
// end.
#include <gtest/gtest.h>

#include "cell/batch/packml.h"

namespace flexcast::cell {
namespace {

using C = PackmlCommand;
using S = PackmlState;

TEST(CellPackml, TheRunningPathGoesThroughStartingToExecute) {
  EXPECT_EQ(command_target(S::kIdle, C::kStart), S::kStarting);
  EXPECT_EQ(state_complete(S::kStarting), S::kExecute);
  EXPECT_EQ(command_target(S::kExecute, C::kStart), std::nullopt);
}

TEST(CellPackml, HoldAndSuspendEndInTheirWaitStatesAndUnholdResumes) {
  EXPECT_EQ(command_target(S::kExecute, C::kHold), S::kHolding);
  EXPECT_EQ(state_complete(S::kHolding), S::kHeld);
  EXPECT_EQ(command_target(S::kHeld, C::kUnhold), S::kExecute);
  EXPECT_EQ(command_target(S::kExecute, C::kSuspend), S::kSuspending);
  EXPECT_EQ(state_complete(S::kSuspending), S::kSuspended);
  EXPECT_EQ(command_target(S::kSuspended, C::kUnhold), S::kExecute);
  EXPECT_EQ(command_target(S::kExecute, C::kUnhold), std::nullopt);
  EXPECT_EQ(command_target(S::kHeld, C::kHold), std::nullopt);
}

TEST(CellPackml, StopAndAbortEndTheBatchAndOnlyResetLeavesThem) {
  for (S s : {S::kStarting, S::kExecute, S::kHolding, S::kHeld, S::kSuspending, S::kSuspended})
    EXPECT_EQ(command_target(s, C::kStop), S::kStopping) << to_string(s);
  EXPECT_EQ(state_complete(S::kStopping), S::kStopped);
  for (S s : {S::kIdle, S::kExecute, S::kHeld, S::kStopped, S::kComplete})
    EXPECT_EQ(command_target(s, C::kAbort), S::kAborting) << to_string(s);
  EXPECT_EQ(command_target(S::kAborted, C::kAbort), std::nullopt);
  EXPECT_EQ(state_complete(S::kAborting), S::kAborted);
  for (S s : {S::kStopped, S::kAborted, S::kComplete}) {
    EXPECT_EQ(command_target(s, C::kReset), S::kResetting);
    EXPECT_EQ(command_target(s, C::kUnhold), std::nullopt);
    EXPECT_EQ(command_target(s, C::kStart), std::nullopt);
  }
  EXPECT_EQ(state_complete(S::kResetting), S::kIdle);
  EXPECT_EQ(command_target(S::kExecute, C::kReset), std::nullopt);
}

TEST(CellPackml, OnlyRunningStatesNeedRecoveryAndOnlyTheyStartSteps) {
  EXPECT_TRUE(is_active(S::kExecute));
  EXPECT_TRUE(is_active(S::kHeld));
  EXPECT_FALSE(is_active(S::kComplete));
  EXPECT_FALSE(is_active(S::kIdle));
  EXPECT_FALSE(blocks_new_steps(S::kExecute));
  EXPECT_TRUE(blocks_new_steps(S::kHolding));
  EXPECT_TRUE(blocks_new_steps(S::kSuspended));
}

TEST(CellPackml, NamesRoundTrip) {
  for (int i = 0; i <= static_cast<int>(S::kComplete); ++i) {
    const S s = static_cast<S>(i);
    EXPECT_EQ(parse_state(to_string(s)), s);
  }
  for (const char* name : {"start", "hold", "unhold", "suspend", "stop", "abort", "reset"})
    EXPECT_STREQ(to_string(*parse_command(name)), name);
  EXPECT_EQ(parse_command("estop"), std::nullopt);  // not a PackML command: the controller's
}

}  // namespace
}  // namespace flexcast::cell
