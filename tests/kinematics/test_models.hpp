// Shared by the kinematics tests: loading the shipped models and deterministic random configurations.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "kinematics/model_toml.hpp"
#include "tests/kinematics/random_configurations.hpp"

namespace arkin::kinematics::testing {

inline RobotModel shipped(const std::string& name) {
  BuiltModel built = load_model("models/" + name + ".toml");
  if (!built.model) {
    ADD_FAILURE() << built.error_text();
    return {};
  }
  return *built.model;
}

// The seed arm with part of its text replaced (shipped: one spherical wrist joint, euler = "ZYZ").
inline RobotModel seed_arm_edited(const std::string& name, const std::string& from_line, const std::string& up_to,
                                  const std::string& replacement) {
  std::ifstream in("models/seed_arm.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::string toml = text.str();
  const std::size_t begin = toml.find(from_line);
  const std::size_t end = up_to.empty() ? begin + from_line.size() : toml.find(up_to, begin);
  if (begin == std::string::npos || end == std::string::npos) {
    ADD_FAILURE() << "models/seed_arm.toml has no " << from_line << " ... " << up_to;
    return {};
  }
  toml.replace(begin, end - begin, replacement);
  BuiltModel built = load_model_string(toml, name, "models");
  if (!built.model) {
    ADD_FAILURE() << built.error_text();
    return {};
  }
  return *built.model;
}

// The spherical wrist actuated through another Euler sequence.
inline RobotModel seed_arm_with_wrist(const std::string& euler) {
  return seed_arm_edited("seed_arm_" + euler, "euler = \"ZYZ\"", "", "euler = \"" + euler + "\"");
}

// Three revolute wrist joints whose axes meet at P but are neither normal to each other nor aligned.
inline RobotModel seed_arm_with_skewed_wrist() {
  const std::string link = "mass = 0.05\ncom = [0.0, 0.0, 0.0]\ninertia = [1e-5, 1e-5, 1e-5, 0.0, 0.0, 0.0]\n";
  const auto joint = [](const char* name, const char* parent, const char* child, const char* xyz, const char* axis) {
    return std::string("[[joint]]\nname = \"") + name + "\"\ntype = \"revolute\"\nparent = \"" + parent +
           "\"\nchild = \"" + child + "\"\nxyz = " + xyz + "\naxis = " + axis +
           "\nlimits = { lower = -3.1, upper = 3.1, velocity = 3.0, acceleration = 15.0, effort = 2.0 }\n\n";
  };
  const std::string wrist = "[[body]]\nname = \"wrist_link_1\"\n" + link + "\n[[body]]\nname = \"wrist_link_2\"\n" +
                            link + "\n" +
                            joint("wrist_1", "forearm", "wrist_link_1", "[0.0, 0.0, 0.22]", "[0.0, 0.0, 1.0]") +
                            joint("wrist_2", "wrist_link_1", "wrist_link_2", "[0.0, 0.0, 0.0]", "[0.0, 0.8, 0.6]") +
                            joint("wrist_3", "wrist_link_2", "end_effector", "[0.0, 0.0, 0.0]", "[0.6, 0.0, 0.8]");
  return seed_arm_edited("seed_arm_skewed", "[[joint]]\nname = \"wrist\"", "# Tool frame", wrist);
}

inline RobotModel model_from_text(const char* text, const std::string& display_name) {
  BuiltModel built = load_model_string(text, display_name, "");
  if (!built.model) {
    ADD_FAILURE() << built.error_text();
    return {};
  }
  return *built.model;
}

// A chain with every kind of joint placement the dynamics factor differently: a fixed mount with an
// origin, a revolute about -z, prismatic joints along an oblique and a coordinate axis, a massive fixed
// bracket mid-chain, a revolute about an oblique axis, a DH joint and a revolute about -x.
inline RobotModel mixed_joints() {
  const char* text = R"(
[robot]
name = "mixed_joints"
[[body]]
name = "b0"
mass = 1.5
com = [0.01, 0.02, 0.03]
inertia = [0.01, 0.012, 0.014, 0.001, 0.0, 0.0]
[[body]]
name = "b1"
mass = 1.2
com = [0.05, 0.0, 0.02]
inertia = [0.004, 0.005, 0.006, 0.0, 0.0005, 0.0]
[[body]]
name = "b2"
mass = 0.8
com = [0.0, 0.03, 0.0]
inertia = [0.003, 0.002, 0.004, 0.0, 0.0, 0.0003]
[[body]]
name = "bracket"
mass = 0.5
com = [0.02, 0.0, -0.01]
inertia = [0.001, 0.001, 0.001, 0.0, 0.0, 0.0]
[[body]]
name = "b4"
mass = 0.9
com = [0.1, 0.01, 0.0]
inertia = [0.002, 0.006, 0.006, 0.0, 0.0, 0.0]
[[body]]
name = "b5"
mass = 0.7
com = [0.0, 0.0, 0.05]
inertia = [0.003, 0.003, 0.001, 0.0002, 0.0, 0.0]
[[body]]
name = "b6"
mass = 0.4
com = [0.02, 0.02, 0.02]
inertia = [0.001, 0.0015, 0.002, 0.0, 0.0, 0.0]
[[body]]
name = "b7"
mass = 0.3
com = [0.0, 0.05, 0.0]
inertia = [0.0008, 0.0005, 0.0008, 0.0, 0.0, 0.0]
[[joint]]
name = "mount"
type = "fixed"
parent = "world"
child = "b0"
xyz = [0.1, -0.2, 0.3]
rpy = [0.1, 0.2, 0.3]
[[joint]]
name = "turn"
type = "revolute"
parent = "b0"
child = "b1"
xyz = [0.0, 0.0, 0.1]
axis = [0.0, 0.0, -1.0]
limits = { lower = -3.0, upper = 3.0 }
[[joint]]
name = "slide"
type = "prismatic"
parent = "b1"
child = "b2"
xyz = [0.05, 0.0, 0.0]
rpy = [0.3, 0.0, 0.0]
axis = [0.6, 0.0, 0.8]
limits = { lower = -0.2, upper = 0.3 }
[[joint]]
name = "bracket"
type = "fixed"
parent = "b2"
child = "bracket"
xyz = [0.0, 0.1, 0.05]
rpy = [0.0, 0.4, 0.0]
[[joint]]
name = "oblique"
type = "revolute"
parent = "bracket"
child = "b4"
xyz = [0.2, 0.0, 0.0]
axis = [0.48, 0.6, 0.64]
limits = { lower = -3.0, upper = 3.0 }
[[joint]]
name = "dh"
type = "revolute"
parent = "b4"
child = "b5"
dh = { a = 0.1, alpha = 0.5, d = 0.05, theta = 0.2 }
limits = { lower = -3.0, upper = 3.0 }
[[joint]]
name = "roll"
type = "revolute"
parent = "b5"
child = "b6"
xyz = [0.0, 0.0, 0.1]
axis = [-1.0, 0.0, 0.0]
limits = { lower = -3.0, upper = 3.0 }
[[joint]]
name = "reach"
type = "prismatic"
parent = "b6"
child = "b7"
xyz = [0.05, 0.0, 0.0]
axis = [0.0, 1.0, 0.0]
limits = { lower = -0.1, upper = 0.1 }
)";
  return model_from_text(text, "mixed_joints.toml");
}

// A tree, not a chain: two arms on a plate that sits on a fixed mount under the world (fixed below fixed),
// one arm ending in a fixed tool body (a fixed leaf), and a cart on a prismatic joint straight under the
// world carrying a pendulum. Segments whose parent is not the one before them.
inline RobotModel branching_tree() {
  const char* text = R"(
[robot]
name = "branching_tree"
[[body]]
name = "mount"
mass = 2.0
com = [0.0, 0.0, 0.02]
inertia = [0.01, 0.01, 0.02, 0.0, 0.0, 0.0]
[[body]]
name = "plate"
mass = 1.0
com = [0.0, 0.0, 0.01]
inertia = [0.005, 0.005, 0.009, 0.0, 0.0, 0.0]
[[body]]
name = "left1"
mass = 0.8
com = [0.0, 0.05, 0.1]
inertia = [0.003, 0.003, 0.001, 0.0, 0.0, 0.0]
[[body]]
name = "left2"
mass = 0.6
com = [0.1, 0.0, 0.0]
inertia = [0.001, 0.002, 0.002, 0.0, 0.0, 0.0]
[[body]]
name = "left_tool"
mass = 0.2
com = [0.02, 0.0, 0.0]
inertia = [0.0002, 0.0002, 0.0002, 0.0, 0.0, 0.0]
[[body]]
name = "right1"
mass = 0.7
com = [0.0, -0.05, 0.08]
inertia = [0.002, 0.002, 0.001, 0.0, 0.0, 0.0]
[[body]]
name = "right2"
mass = 0.4
com = [0.0, 0.0, 0.05]
inertia = [0.001, 0.001, 0.0005, 0.0, 0.0, 0.0]
[[body]]
name = "cart"
mass = 1.5
com = [0.0, 0.0, 0.0]
inertia = [0.004, 0.006, 0.008, 0.0, 0.0, 0.0]
[[body]]
name = "pole"
mass = 0.3
com = [0.0, 0.0, 0.2]
inertia = [0.004, 0.004, 0.0001, 0.0, 0.0, 0.0]
[[joint]]
name = "mount"
type = "fixed"
parent = "world"
child = "mount"
xyz = [0.0, 0.0, 0.1]
[[joint]]
name = "plate"
type = "fixed"
parent = "mount"
child = "plate"
xyz = [0.0, 0.0, 0.04]
rpy = [0.0, 0.0, 0.3]
[[joint]]
name = "left_turn"
type = "revolute"
parent = "plate"
child = "left1"
xyz = [0.0, 0.1, 0.02]
axis = [0.0, 0.0, 1.0]
limits = { lower = -3.0, upper = 3.0 }
[[joint]]
name = "left_bend"
type = "revolute"
parent = "left1"
child = "left2"
xyz = [0.0, 0.05, 0.2]
axis = [0.0, 1.0, 0.0]
limits = { lower = -3.0, upper = 3.0 }
[[joint]]
name = "left_tool"
type = "fixed"
parent = "left2"
child = "left_tool"
xyz = [0.2, 0.0, 0.0]
rpy = [0.2, 0.0, 0.0]
[[joint]]
name = "right_turn"
type = "revolute"
parent = "plate"
child = "right1"
xyz = [0.0, -0.1, 0.02]
rpy = [0.0, 0.5, 0.0]
axis = [1.0, 0.0, 0.0]
limits = { lower = -3.0, upper = 3.0 }
[[joint]]
name = "right_reach"
type = "prismatic"
parent = "right1"
child = "right2"
xyz = [0.0, -0.05, 0.15]
axis = [0.0, 0.0, 1.0]
limits = { lower = -0.1, upper = 0.1 }
[[joint]]
name = "slide"
type = "prismatic"
parent = "world"
child = "cart"
xyz = [0.5, 0.0, 0.0]
axis = [1.0, 0.0, 0.0]
limits = { lower = -0.3, upper = 0.3 }
[[joint]]
name = "swing"
type = "revolute"
parent = "cart"
child = "pole"
axis = [0.0, 1.0, 0.0]
limits = { lower = -3.0, upper = 3.0 }
)";
  return model_from_text(text, "branching_tree.toml");
}

// A shipped model by name, "mixed_joints" or "branching_tree".
inline RobotModel test_model(const std::string& name) {
  if (name == "mixed_joints") return mixed_joints();
  if (name == "branching_tree") return branching_tree();
  return shipped(name);
}

}  // namespace arkin::kinematics::testing
