// arkin-arm profiles: joint limits in the robot model's shape -> drive units with the master's scaling,
// errors that name file:line:key, and a drive built from a profile refusing a target beyond its limit.
#include "hal/virtual_arm/arm_profile.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "hal/canopen/cob_id.hpp"
#include "loopback_rig.hpp"

namespace {

using namespace arkin::hal;
using arkin::hal::testing::LoopbackRig;

std::string six_joints(const std::string& first_joint_extra) {
  std::string text = "[defaults]\nlag_s = 0.01\nfollowing_window = 0.1\n";
  for (int j = 0; j < 6; ++j) {
    text += "[[joint]]\nname = \"j" + std::to_string(j + 1) + "\"\n";
    text += j == 0 ? "limits = { lower = -1.0, upper = 1.5, velocity = 2.0, acceleration = 8.0 }\n" + first_joint_extra
                   : "limits = { lower = -2.5, upper = 2.5, velocity = 3.0, acceleration = 10.0, effort = 5.0 }\n";
  }
  return text;
}

TEST(ArmProfile, JointLimitsBecomeDriveCountsWithTheMastersScaling) {
  ArmModel m;
  ASSERT_EQ(parse_arm_profile(six_joints("initial = 0.5\n"), "arm.toml", 1, 6, m), "");
  EXPECT_EQ(m.nodes, 6u);
  EXPECT_EQ(m.node_ids[5], 6);
  EXPECT_EQ(m.drives[0].min_counts, -100000);
  EXPECT_EQ(m.drives[0].max_counts, 150000);
  EXPECT_DOUBLE_EQ(m.drives[0].v_max, 200000.0);
  EXPECT_DOUBLE_EQ(m.drives[0].a_max, 800000.0);
  EXPECT_EQ(m.drives[0].initial_counts, 50000);
  EXPECT_DOUBLE_EQ(m.drives[0].lag_s, 0.01) << "from [defaults]";
  EXPECT_EQ(m.drives[0].following_window, 10000u);
  // Joint 2 is mounted reversed and joint 3 has a 5000-count offset in default_bus_config: the drive's
  // window is the same joint range seen through that scaling.
  EXPECT_EQ(m.drives[1].min_counts, -250000);
  EXPECT_EQ(m.drives[1].max_counts, 250000);
  EXPECT_EQ(m.drives[2].min_counts, -245000);
  EXPECT_EQ(m.drives[2].max_counts, 255000);
  EXPECT_EQ(m.drives[2].initial_counts, 2000) << "absent initial keeps the default model's power-on position";
}

TEST(ArmProfile, ExplicitScalingOverridesTheDefault) {
  ArmModel m;
  ASSERT_EQ(
      parse_arm_profile(six_joints("counts_per_rad = 1000.0\nsign = -1\noffset_counts = 10\n"), "arm.toml", 1, 6, m),
      "");
  EXPECT_EQ(m.drives[0].min_counts, -1490);
  EXPECT_EQ(m.drives[0].max_counts, 1010);
}

TEST(ArmProfile, ProblemsNameFileLineAndKey) {
  ArmModel m;
  EXPECT_EQ(parse_arm_profile(six_joints(""), "arm.toml", 1, 5, m),
            "arm.toml:4: joint: expected 5 [[joint]] tables (one per node of --nodes), got 6\n");
  const std::string swapped =
      "[[joint]]\nlimits = { lower = 1.0, upper = -1.0, velocity = 2.0, acceleration = 8.0 }\nsing = 1\n";
  const std::string e = parse_arm_profile(swapped, "arm.toml", 1, 1, m);
  EXPECT_NE(e.find("arm.toml:3: joint[0].sing: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("joint[0].limits.upper: expected upper > lower"), std::string::npos) << e;
  const std::string no_velocity = "[[joint]]\nlimits = { lower = -1.0, upper = 1.0, acceleration = 8.0 }\n";
  EXPECT_NE(parse_arm_profile(no_velocity, "arm.toml", 1, 1, m).find("joint[0].limits.velocity"), std::string::npos);
  EXPECT_NE(parse_arm_profile("[[joint]\n", "arm.toml", 1, 1, m).find("arm.toml:1"), std::string::npos);
  EXPECT_NE(load_arm_profile("/nonexistent/arm.toml", 1, 1, m).find("/nonexistent/arm.toml"), std::string::npos);
}

TEST(ArmProfile, TheSeedArmProfileInTheTreeLoads) {
  ArmModel m;
  ASSERT_EQ(load_arm_profile("hal/virtual_arm/profiles/seed_arm.toml", 1, 6, m), "");
  EXPECT_EQ(m.drives[1].min_counts, -209400);  // shoulder, +/-2.094 rad
  EXPECT_EQ(m.drives[1].max_counts, 209400);
}

// The master's gate allows +/-2.9 rad; the profile's drive 1 only [-1.0, 1.5]: driving joint 1 towards 2.0
// gets refused by the drive with EMCY "reference limit", and the master stops the stream on it.
TEST(ArmProfile, DriveFromAProfileRefusesTargetsBeyondItsLimitsAndTheMasterStops) {
  ArmModel m;
  ASSERT_EQ(parse_arm_profile(six_joints(""), "arm.toml", 1, 6, m), "");
  LoopbackRig rig(&m);
  ASSERT_TRUE(rig.up().ok);
  JointArray request = rig.ws.gated;
  request[0] = 2.0;
  bool stopped = false;
  double last_sent = 0.0;
  for (int k = 0; k < 2000 && !stopped; ++k) {
    stopped = rig.cycle(request).safe_stop;
    if (!stopped) last_sent = rig.ws.gated[0];
  }
  ASSERT_TRUE(stopped);
  EXPECT_GT(last_sent, 1.5) << "the master's gate let the target past the drive's limit";
  EXPECT_GE(rig.arm->node(0).counters().refused_targets, 1u);
  EXPECT_LE(rig.arm->node(0).target_counts(), 150000) << "the drive never took a target beyond its limit";
  EXPECT_EQ(rig.ws.safe_stop, SafeStopReason::kEmergency);
  EXPECT_EQ(rig.ws.safe_stop_code, canopen::kEmcyReferenceLimit);
  EXPECT_EQ(rig.ws.safe_stop_node, 1);
}

}  // namespace
