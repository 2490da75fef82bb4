#include <gtest/gtest.h>

#include <cmath>

#include "hal/cia402/drive_state.hpp"
#include "hal/cia402/joint_scaling.hpp"

namespace {

using namespace arkin::hal::cia402;

TEST(Cia402, StatuswordRoundTripsEveryState) {
  for (DriveState s : {DriveState::kNotReadyToSwitchOn, DriveState::kSwitchOnDisabled, DriveState::kReadyToSwitchOn,
                       DriveState::kSwitchedOn, DriveState::kOperationEnabled, DriveState::kQuickStopActive,
                       DriveState::kFaultReactionActive, DriveState::kFault}) {
    EXPECT_EQ(decode_statusword(statusword_for(s)), s) << to_string(s);
  }
  EXPECT_EQ(decode_statusword(0x0637), DriveState::kOperationEnabled);  // + target reached, remote
  EXPECT_EQ(decode_statusword(0x2218), DriveState::kFault);             // + following error
}

TEST(Cia402, EnableSequenceFromSwitchOnDisabledAndFault) {
  DriveState s = DriveState::kFault;
  std::uint16_t previous = 0;
  std::uint16_t sequence[8] = {};
  int steps = 0;
  while (s != DriveState::kOperationEnabled && steps < 8) {
    const std::uint16_t cw = next_command_to_enable(s);
    sequence[steps++] = cw;
    s = apply_controlword(s, cw, (cw & 0x80) && !(previous & 0x80));
    previous = cw;
  }
  ASSERT_EQ(s, DriveState::kOperationEnabled);
  ASSERT_EQ(steps, 4);
  EXPECT_EQ(sequence[0], 0x80);
  EXPECT_EQ(sequence[1], 0x06);
  EXPECT_EQ(sequence[2], 0x07);
  EXPECT_EQ(sequence[3], 0x0F);
}

TEST(Cia402, QuickStopAndIllegalTransitions) {
  EXPECT_EQ(apply_controlword(DriveState::kOperationEnabled, kCmdQuickStop, false), DriveState::kQuickStopActive);
  EXPECT_EQ(apply_controlword(DriveState::kQuickStopActive, kCmdEnableOperation, false), DriveState::kQuickStopActive);
  EXPECT_EQ(apply_controlword(DriveState::kQuickStopActive, kCmdDisableVoltage, false), DriveState::kSwitchOnDisabled);
  // Enable operation straight from switch-on disabled is not a transition.
  EXPECT_EQ(apply_controlword(DriveState::kSwitchOnDisabled, kCmdEnableOperation, false),
            DriveState::kSwitchOnDisabled);
  // Fault reset needs the rising edge.
  EXPECT_EQ(apply_controlword(DriveState::kFault, kCmdFaultReset, false), DriveState::kFault);
}

TEST(JointScaling, CountsRoundTripWithSignAndOffset) {
  const JointScaling s{100000.0, -1, 5000};
  EXPECT_EQ(to_counts(s, 0.0), 5000);
  EXPECT_EQ(to_counts(s, 1.0), -95000);
  EXPECT_NEAR(to_radians(s, to_counts(s, 0.123456)), 0.123456, 1e-5);
  EXPECT_EQ(to_counts(s, -1e9), INT32_MAX);  // saturates instead of wrapping
}

}  // namespace
