// URDF import through urdfdom (host only: target arkin::kinematics_urdf). Start-up only.
//
// Joints: revolute, continuous (limits -pi..pi), prismatic and fixed, with <origin>, <axis>, <limit> and
// <dynamics damping>; links with <inertial>. Refused with a message naming the joint: floating and planar
// joints, <mimic> joints (the loop commands every DOF on its own), and closed chains (a link that is the
// child of two joints). The URDF root link is the world when it has no mass, otherwise a body fixed to the
// world. Links without inertia that hang on fixed joints (tool flanges, sensor frames) get a negligible
// 1e-9 kg so the model stays valid. DOF order: depth-first from the root, sibling joints by name (urdfdom
// keeps joints in a map).
//
// Visuals (every <visual> of a link) become kinematics::VisualGeometry: meshes with their scale, boxes,
// cylinders (along z, as URDF has them) and spheres, placed by <visual><origin>, coloured by the visual's
// <material> (its own <color>, or the robot's top-level material of that name). Mesh file names:
// `package://pkg/rest` through the package path (below), `file://` and plain paths relative to the URDF's
// folder. <collision> shapes fit each body's interference capsule radius (docs/KINEMATICS.md).
//
// A package `pkg` is a folder named `pkg`, or a folder whose package.xml says <name>pkg</name>, found in (or
// as) one of the search folders: the `package_paths` in order, then the ROS_PACKAGE_PATH entries.
#pragma once

#include <string>
#include <vector>

#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

struct UrdfOptions {
  std::string tool_link;                   // empty: the deepest link
  std::vector<std::string> package_paths;  // searched for package:// before ROS_PACKAGE_PATH
  bool use_ros_package_path = true;        // read the ROS_PACKAGE_PATH environment variable
};

// The description before build_model() (what `arkin model convert` writes); errors name the file and the
// link or joint.
struct UrdfDescription {
  ModelDescription description;
  std::vector<std::string> errors;
};

UrdfDescription describe_urdf_string(const std::string& xml, const std::string& display_name, const std::string& folder,
                                     const UrdfOptions& options = {});
UrdfDescription describe_urdf(const std::string& path, const UrdfOptions& options = {});

BuiltModel import_urdf(const std::string& path, const UrdfOptions& options = {});
BuiltModel import_urdf_string(const std::string& xml, const std::string& display_name, const std::string& folder,
                              const UrdfOptions& options = {});
BuiltModel import_urdf_string(const std::string& xml, const std::string& display_name, const std::string& folder,
                              const std::string& tool_link);

// The folder of package `package` on the search path above; empty when not found.
std::string find_ros_package(const std::string& package, const UrdfOptions& options);

}  // namespace arkin::kinematics
