// The drives of a real arm from a file: scaling from counts per revolution and gear ratio, direction, home
// offset, limits narrowing the robot model's, timing, and errors that name the file, line and key.
#include "hal/master/drive_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "base/config/reader.hpp"

namespace {

using namespace arkin::hal;

std::string parse(const std::string& text, DriveSetup& out) {
  const arkin::config::Loaded loaded = arkin::config::load_string(text, "drives.toml");
  if (!loaded.reader) return loaded.error;
  out.source = "drives.toml";
  read_drive_setup(*loaded.reader, "/arm", {}, out);
  return loaded.reader->ok() ? std::string() : loaded.reader->errors().text();
}

TEST(DriveFile, ScalingFromEncoderAndGearDirectionOffsetAndTiming) {
  DriveSetup s;
  ASSERT_EQ(parse(R"(
period_ms = 2
transition_timeout_ms = 250
lost_tpdo_limit = 3
[defaults]
counts_per_rev = 131072
gear_ratio = 100
[[drive]]
name = "shoulder_pan"
node = 11
[[drive]]
node = 12
gear_ratio = 160
sign = -1
home_offset_counts = -4200
eds = "servo.eds"
[[drive]]
node = 13
counts_per_rad = 250000
limits = { lower = -1.0, velocity = 0.5 }
)",
                  s),
            "");
  ASSERT_EQ(s.bus.nodes, 3u);
  EXPECT_EQ(s.bus.gate.period_ns, 2'000'000);
  EXPECT_EQ(s.bus.transition_timeout_ns, 250'000'000);
  EXPECT_EQ(s.bus.lost_tpdo_limit, 3u);
  EXPECT_EQ(s.bus.drives[0].node_id, 11);
  EXPECT_NEAR(s.bus.drives[0].scaling.counts_per_rad, 131072.0 * 100.0 / (2 * std::numbers::pi), 1e-6);
  EXPECT_EQ(s.bus.drives[0].scaling.sign, 1);
  EXPECT_NEAR(s.bus.drives[1].scaling.counts_per_rad, 131072.0 * 160.0 / (2 * std::numbers::pi), 1e-6);
  EXPECT_EQ(s.bus.drives[1].scaling.sign, -1);
  EXPECT_EQ(s.bus.drives[1].scaling.offset_counts, -4200);
  EXPECT_EQ(s.eds[1], "/arm/servo.eds");
  EXPECT_EQ(s.names[0], "shoulder_pan");
  EXPECT_DOUBLE_EQ(s.bus.drives[2].scaling.counts_per_rad, 250000.0);
  // Limits: the file's narrow the model's, absent ones are the model's.
  const std::vector<JointLimits> model = {{-3, 3, 2, 10}, {-2, 2, 2, 10}, {-2, 2, 2, 10}};
  EXPECT_EQ(finish_drive_setup(s, &model),
            "drives.toml: drive[1] (node 12): eds: /arm/servo.eds:0: cannot open the file\n");
  s.eds[1] = ARKIN_SOURCE_DIR "/hal/virtual_arm/arkin-arm.eds";
  ASSERT_EQ(finish_drive_setup(s, &model), "");
  EXPECT_TRUE(s.bus.drives[1].objects.from_eds);
  EXPECT_TRUE(s.bus.drives[1].objects.consumer_heartbeat);
  EXPECT_FALSE(s.bus.drives[0].objects.from_eds);
  EXPECT_EQ(s.bus.gate.limits[0].q_min, -3.0);
  EXPECT_EQ(s.bus.gate.limits[2].q_min, -1.0);
  EXPECT_EQ(s.bus.gate.limits[2].q_max, 2.0);
  EXPECT_EQ(s.bus.gate.limits[2].v_max, 0.5);
  EXPECT_EQ(s.bus.gate.limits[2].a_max, 10.0);
}

TEST(DriveFile, ProblemsNameTheLineAndKey) {
  DriveSetup s;
  const std::string e = parse(R"(
[[drive]]
node = 1
counts_per_rev = 4096
counts_per_rad = 1000
[[drive]]
node = 1
sign = 0
counts_per_rev = 4096
[[drive]]
node = 3
[[drive]]
node = 4
counts_per_rad = 1000
limits = { lower = 1.0, upper = -1.0 }
speed = 3
)",
                              s);
  EXPECT_NE(e.find("drives.toml:4: drive[0].counts_per_rev: give counts_per_rad or counts_per_rev, not both"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("drives.toml:7: drive[1].node: node 1 is already drive[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("drives.toml:8: drive[1].sign: expected 1 or -1, got 0"), std::string::npos) << e;
  EXPECT_NE(e.find("drive[2].counts_per_rev: expected counts_per_rev (and gear_ratio) or counts_per_rad"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("drive[3].limits.upper: expected upper > lower"), std::string::npos) << e;
  EXPECT_NE(e.find("drives.toml:16: drive[3].speed: unknown key"), std::string::npos) << e;
}

TEST(DriveFile, AJointRangeOutsideTheDrivesCountRangeIsRefused) {
  DriveSetup s;
  ASSERT_EQ(parse("[[drive]]\nnode = 1\ncounts_per_rad = 1e9\n", s), "");
  const std::string e = finish_drive_setup(s, nullptr);  // +-2.9 rad at 1e9 counts/rad
  EXPECT_NE(e.find("32-bit position range"), std::string::npos) << e;
}

TEST(DriveFile, ModelWithAnotherJointCountIsRefused) {
  DriveSetup s;
  ASSERT_EQ(parse("[[drive]]\nnode = 1\ncounts_per_rad = 1e5\n", s), "");
  const std::vector<JointLimits> model(6, JointLimits{-1, 1, 1, 1});
  EXPECT_NE(finish_drive_setup(s, &model).find("1 drives for a robot model of 6 joints"), std::string::npos);
}

TEST(DriveFile, TheShippedExampleLoads) {
  DriveSetup s;
  ASSERT_EQ(load_drive_file(ARKIN_SOURCE_DIR "/docs/examples/ur5_drives.toml", s), "");
  EXPECT_EQ(s.bus.nodes, 6u);
  EXPECT_EQ(finish_drive_setup(s, nullptr), "");
}

TEST(DriveFile, RealBusesNeedTheArmsOwnDrives) {
  EXPECT_TRUE(needs_drive_file("can0"));
  EXPECT_TRUE(needs_drive_file("slcan0"));
  EXPECT_FALSE(needs_drive_file("vcan0"));
  EXPECT_FALSE(needs_drive_file("loopback"));
  const DriveSetup demo = demo_drive_setup({1, 2, 3, 4, 5, 6}, 4'000'000);
  EXPECT_EQ(demo.bus.drives[1].scaling.sign, -1);  // the demo arm's reversed joint 2
}

}  // namespace
