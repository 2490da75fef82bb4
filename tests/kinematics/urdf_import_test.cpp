// URDF import (host only): structure, limits, inertia frames and mesh names survive; FK matches the TOML
// twin of the same arm; malformed files are reported.
#include "kinematics/urdf_import.hpp"

#include <gtest/gtest.h>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/ik_closed_form.hpp"
#include "kinematics/model_toml.hpp"
#include "tests/kinematics/arm_forms.hpp"

namespace {

using namespace arkin;
using namespace arkin::kinematics;

const char* kUrdf = R"(<?xml version="1.0"?>
<robot name="two_link">
  <link name="base_link"/>
  <link name="upper">
    <inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/></inertial>
    <visual><geometry><mesh filename="meshes/upper.stl"/></geometry></visual>
  </link>
  <link name="lower">
    <inertial><origin xyz="0 0 0.08" rpy="0 0 0"/><mass value="0.8"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="tool0"/>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="upper"/><origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="20" velocity="3"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/><child link="lower"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="lower"/><child link="tool0"/><origin xyz="0 0 0.25" rpy="0 0 0"/>
  </joint>
</robot>)";

TEST(UrdfImport, KeepsJointsLimitsMassesMeshesAndKinematics) {
  BuiltModel built = import_urdf_string(kUrdf, "two_link.urdf", "/robots", "tool0");
  ASSERT_TRUE(built.model) << built.error_text();
  const RobotModel& m = *built.model;
  EXPECT_EQ(m.dof, 2);
  EXPECT_EQ(m.bodies.size(), 3u);  // base_link is the world
  EXPECT_EQ(m.joints.size(), 3u);
  EXPECT_DOUBLE_EQ(m.dof_limits[0].lower, -2.0);
  EXPECT_DOUBLE_EQ(m.dof_limits[0].effort, 20.0);
  EXPECT_NEAR(m.dof_limits[1].upper, 3.141592653589793, 1e-12);  // continuous
  const int upper = m.body_index("upper");
  ASSERT_GE(upper, 0);
  EXPECT_EQ(m.bodies[static_cast<std::size_t>(upper)].visual_file, "/robots/meshes/upper.stl");
  EXPECT_DOUBLE_EQ(m.bodies[static_cast<std::size_t>(upper)].inertia.mass, 1.5);
  KinData data;
  JointVector q(2);
  q << 0.5, -0.3;
  ASSERT_TRUE(forward_kinematics(m, data, q).is_ok());
  // Planar in x-z: rotation about +y by q takes +z to +x.
  const Eigen::Vector3d expected(0.3 * std::sin(0.5) + 0.25 * std::sin(0.2), 0.0,
                                 0.1 + 0.3 * std::cos(0.5) + 0.25 * std::cos(0.2));
  EXPECT_LT((data.T_world_tool.t - expected).norm(), 1e-12);
}

TEST(UrdfImport, MalformedAndMissingFilesAreReported) {
  BuiltModel bad = import_urdf_string(
      "<robot name=\"x\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\">"
      "</joint></robot>",
      "bad.urdf", "");
  ASSERT_FALSE(bad.model);
  EXPECT_NE(bad.error_text().find("bad.urdf"), std::string::npos);
  BuiltModel missing = import_urdf("no_such.urdf");
  ASSERT_FALSE(missing.model);
  EXPECT_NE(missing.error_text().find("no_such.urdf: cannot open file"), std::string::npos);
}

// A UR arm imported from a URDF written as ur_description writes it (xyz/rpy origins) gets the UR closed form,
// recognised from its axes, with the DH table's solutions.
TEST(UrdfImport, UrDescriptionArmsGetTheUrClosedFormWithTheDhTablesSolutions) {
  using namespace arkin::kinematics::testing;
  for (const UrDimensions& u : {kUr5, kUr10, kUr3}) {
    BuiltModel built = import_urdf_string(ur_description_style_urdf(u), std::string(u.name) + ".urdf", "", "tool0");
    ASSERT_TRUE(built.model) << built.error_text();
    const RobotModel& urdf = *built.model;
    const RobotModel dh = from_toml(ur_dh_toml(u), std::string(u.name) + "_dh.toml");
    ASSERT_EQ(urdf.closed_form, ClosedFormKind::kUrType) << u.name;
    IkWorkspace ws_urdf, ws_dh;
    KinData check;
    Random random(41);
    double worst_difference = 0.0, worst_residual = 0.0;
    for (int trial = 0; trial < 500; ++trial) {
      const JointVector q = random.within_limits(dh), seed = random.within_limits(dh);
      const Pose3 target = tool_pose(dh, check, q);
      const IkResult a = solve_closed_form(urdf, ws_urdf, target, seed);
      const IkResult b = solve_closed_form(dh, ws_dh, target, seed);
      ASSERT_TRUE(a.ok() && b.ok()) << u.name << " trial " << trial;
      worst_difference = std::max(worst_difference, (a.q - b.q).cwiseAbs().maxCoeff());
      const Pose3 reached = tool_pose(dh, check, a.q);
      worst_residual =
          std::max({worst_residual, translation_distance(reached, target), rotation_error_rad(reached.R, target.R)});
    }
    EXPECT_LT(worst_difference, 1e-9) << u.name;
    EXPECT_LT(worst_residual, 1e-9) << u.name;
  }
}

}  // namespace
