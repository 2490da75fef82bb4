// Robot description texts for tests and benchmarks (no GoogleTest dependency): UR arms as DH tables and as
// ur_description writes them (TOML and URDF), KR6- and IRB 120-like arms, any six-joint DH table.
#pragma once

#include <cstdio>
#include <string>

#include "tests/kinematics/random_configurations.hpp"

namespace arkin::kinematics::testing {

// Published UR DH lengths, and ur_description's offsets along the parallel axes (shoulder, elbow; wrist 1 is
// d4 - shoulder + elbow).
struct UrDimensions {
  const char* name;
  double d1, a2, a3, d4, d5, d6;
  double shoulder_offset, elbow_offset;
};
inline constexpr UrDimensions kUr5{"ur5", 0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823, 0.13585, 0.1197};
inline constexpr UrDimensions kUr10{"ur10", 0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922, 0.220941, 0.1719};
inline constexpr UrDimensions kUr3{"ur3", 0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819, 0.1198, 0.0925};

inline std::string number(double x) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

inline std::string link_bodies(int count) {
  std::string text;
  for (int i = 0; i <= count; ++i) {
    text += "[[body]]\nname = \"link" + std::to_string(i) +
            "\"\nmass = 1.0\ncom = [0.0, 0.0, 0.0]\ninertia = [0.01, 0.01, 0.01, 0.0, 0.0, 0.0]\n\n";
  }
  return text;
}

inline std::string revolute_joint(int i, const std::string& placement, double lower, double upper) {
  return "[[joint]]\nname = \"joint" + std::to_string(i) + "\"\ntype = \"revolute\"\nparent = \"link" +
         std::to_string(i - 1) + "\"\nchild = \"link" + std::to_string(i) + "\"\n" + placement +
         "\nlimits = { lower = " + number(lower) + ", upper = " + number(upper) +
         ", velocity = 3.0, acceleration = 15.0, effort = 100.0 }\n\n";
}

inline std::string dh_placement(double a, double alpha, double d, double theta) {
  return "dh = { a = " + number(a) + ", alpha = " + number(alpha) + ", d = " + number(d) +
         ", theta = " + number(theta) + " }";
}

inline std::string mount_joint(const std::string& rpy = "[0.0, 0.0, 0.0]") {
  return "[[joint]]\nname = \"mount\"\ntype = \"fixed\"\nparent = \"world\"\nchild = \"link0\"\nrpy = " + rpy + "\n\n";
}

// One DH row per joint: a, alpha, d, theta offset, lower, upper.
struct DhRow {
  double a, alpha, d, theta, lower, upper;
};

inline std::string dh_arm_toml(const std::string& name, const DhRow (&rows)[6]) {
  std::string text = "[robot]\nname = \"" + name + "\"\n\n" + link_bodies(6) + mount_joint();
  for (int i = 0; i < 6; ++i) {
    const DhRow& r = rows[i];
    text += revolute_joint(i + 1, dh_placement(r.a, r.alpha, r.d, r.theta), r.lower, r.upper);
  }
  return text + "[tool]\nbody = \"link6\"\n";
}

constexpr double kHalfPi = 1.5707963267948966;
constexpr double kTurn = 6.283185307179586;

inline std::string ur_dh_toml(const UrDimensions& u) {
  const DhRow rows[6] = {{0, kHalfPi, u.d1, 0, -kTurn, kTurn},  {u.a2, 0, 0, 0, -kTurn, kTurn},
                         {u.a3, 0, 0, 0, -kTurn, kTurn},        {0, kHalfPi, u.d4, 0, -kTurn, kTurn},
                         {0, -kHalfPi, u.d5, 0, -kTurn, kTurn}, {0, 0, u.d6, 0, -kTurn, kTurn}};
  return dh_arm_toml(std::string(u.name) + "_dh", rows);
}

// As ur_description (ROS 1 ur*.urdf.xacro) writes it; the mount turns base_link by pi so that the world is its `base`
// frame (DH frame 0) and tool0 the DH flange: the same q gives the same tool pose as the DH table.
inline std::string ur_description_style_toml(const UrDimensions& u) {
  const double wrist_1 = u.d4 - u.shoulder_offset + u.elbow_offset;
  const auto xyz_rpy_axis = [](double x, double y, double z, const char* rpy, const char* axis) {
    return "xyz = [" + number(x) + ", " + number(y) + ", " + number(z) + "]\nrpy = " + rpy + "\naxis = " + axis;
  };
  const char* none = "[0.0, 0.0, 0.0]";
  const char* pitch = "[0.0, 1.5707963267948966, 0.0]";
  std::string text = "[robot]\nname = \"" + std::string(u.name) + "_urdf_style\"\n\n" + link_bodies(6) +
                     mount_joint("[0.0, 0.0, 3.141592653589793]");
  text += revolute_joint(1, xyz_rpy_axis(0, 0, u.d1, none, "[0.0, 0.0, 1.0]"), -kTurn, kTurn);
  text += revolute_joint(2, xyz_rpy_axis(0, u.shoulder_offset, 0, pitch, "[0.0, 1.0, 0.0]"), -kTurn, kTurn);
  text += revolute_joint(3, xyz_rpy_axis(0, -u.elbow_offset, -u.a2, none, "[0.0, 1.0, 0.0]"), -kTurn, kTurn);
  text += revolute_joint(4, xyz_rpy_axis(0, 0, -u.a3, pitch, "[0.0, 1.0, 0.0]"), -kTurn, kTurn);
  text += revolute_joint(5, xyz_rpy_axis(0, wrist_1, 0, none, "[0.0, 0.0, 1.0]"), -kTurn, kTurn);
  text += revolute_joint(6, xyz_rpy_axis(0, 0, u.d5, none, "[0.0, 1.0, 0.0]"), -kTurn, kTurn);
  return text + "[tool]\nbody = \"link6\"\nxyz = [0.0, " + number(u.d6) +
         ", 0.0]\nrpy = [-1.5707963267948966, 0.0, 0.0]\n";
}

// The same as URDF (ur_description's joint names and origins), for the importer.
inline std::string ur_description_style_urdf(const UrDimensions& u) {
  const double wrist_1 = u.d4 - u.shoulder_offset + u.elbow_offset;
  const char* links[] = {"base_link",    "shoulder_link", "upper_arm_link", "forearm_link",
                         "wrist_1_link", "wrist_2_link",  "wrist_3_link"};
  std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"" + std::string(u.name) + "\">\n  <link name=\"world\"/>\n";
  for (const char* l : links) {
    xml += std::string("  <link name=\"") + l +
           "\"><inertial><mass value=\"1.0\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" "
           "izz=\"0.01\"/></inertial></link>\n";
  }
  xml += "  <link name=\"tool0\"/>\n";
  xml +=
      "  <joint name=\"world_joint\" type=\"fixed\"><parent link=\"world\"/><child link=\"base_link\"/>"
      "<origin xyz=\"0 0 0\" rpy=\"0 0 3.141592653589793\"/></joint>\n";
  struct Row {
    const char* name;
    double x, y, z;
    const char* rpy;
    const char* axis;
  };
  const Row rows[6] = {{"shoulder_pan_joint", 0, 0, u.d1, "0 0 0", "0 0 1"},
                       {"shoulder_lift_joint", 0, u.shoulder_offset, 0, "0 1.5707963267948966 0", "0 1 0"},
                       {"elbow_joint", 0, -u.elbow_offset, -u.a2, "0 0 0", "0 1 0"},
                       {"wrist_1_joint", 0, 0, -u.a3, "0 1.5707963267948966 0", "0 1 0"},
                       {"wrist_2_joint", 0, wrist_1, 0, "0 0 0", "0 0 1"},
                       {"wrist_3_joint", 0, 0, u.d5, "0 0 0", "0 1 0"}};
  for (int i = 0; i < 6; ++i) {
    const Row& r = rows[i];
    xml += std::string("  <joint name=\"") + r.name + "\" type=\"revolute\"><parent link=\"" + links[i] +
           "\"/><child link=\"" + links[i + 1] + "\"/><origin xyz=\"" + number(r.x) + " " + number(r.y) + " " +
           number(r.z) + "\" rpy=\"" + r.rpy + "\"/><axis xyz=\"" + r.axis +
           "\"/><limit lower=\"-6.283185307179586\" upper=\"6.283185307179586\" effort=\"100\" velocity=\"3\"/>"
           "</joint>\n";
  }
  xml +=
      "  <joint name=\"wrist_3_link-tool0_fixed_joint\" type=\"fixed\"><parent link=\"wrist_3_link\"/>"
      "<child link=\"tool0\"/><origin xyz=\"0 " +
      number(u.d6) + " 0\" rpy=\"-1.5707963267948966 0 0\"/></joint>\n</robot>\n";
  return xml;
}

constexpr double kDeg = 3.141592653589793 / 180.0;

// A KUKA KR 6 R900-like arm (published dimensions: a1 0.025, d1 0.400, a2 0.455, a3 0.035, d4 0.420, d6 0.080)
// with its axis ranges.
inline std::string kr6_like_dh_toml() {
  const DhRow rows[6] = {
      {0.025, -kHalfPi, 0.400, 0, -170 * kDeg, 170 * kDeg}, {0.455, 0, 0, 0, -190 * kDeg, 45 * kDeg},
      {0.035, -kHalfPi, 0, 0, -120 * kDeg, 156 * kDeg},     {0, kHalfPi, 0.420, 0, -185 * kDeg, 185 * kDeg},
      {0, -kHalfPi, 0, 0, -120 * kDeg, 120 * kDeg},         {0, 0, 0.080, 0, -350 * kDeg, 350 * kDeg}};
  return dh_arm_toml("kr6_like", rows);
}

// An ABB IRB 120-like arm (d1 0.290, a2 0.270, a3 0.070, d4 0.302, d6 0.072) with its axis ranges.
inline std::string irb120_like_dh_toml() {
  const DhRow rows[6] = {
      {0, -kHalfPi, 0.290, 0, -165 * kDeg, 165 * kDeg}, {0.270, 0, 0, -kHalfPi, -110 * kDeg, 110 * kDeg},
      {0.070, -kHalfPi, 0, 0, -110 * kDeg, 70 * kDeg},  {0, kHalfPi, 0.302, 0, -160 * kDeg, 160 * kDeg},
      {0, -kHalfPi, 0, 0, -120 * kDeg, 120 * kDeg},     {0, 0, 0.072, 0, -400 * kDeg, 400 * kDeg}};
  return dh_arm_toml("irb120_like", rows);
}

// A general 6R arm: link lengths a in [0.05, 0.4] m, offsets d in [0, 0.3] m and oblique twists of 0.3 to 2.8 rad
// either way (no two axes parallel or normal: no spherical wrist, no closed form), every joint within +-limit.
inline std::string general_6r_toml(Random& random, const std::string& name, double limit) {
  DhRow rows[6];
  for (DhRow& row : rows) {
    const double a = random.uniform(0.05, 0.4);
    const double twist = random.uniform(0.3, 2.8) * (random.uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0);
    row = {a, twist, random.uniform(0.0, 0.3), 0.0, -limit, limit};
  }
  return dh_arm_toml(name, rows);
}

}  // namespace arkin::kinematics::testing
