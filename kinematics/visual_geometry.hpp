// What a body looks like: the visual shapes a model file attaches to a body, kept as data for the renderer
// (the kinematics never reads them). A mesh file (VRML97, STL, COLLADA, Wavefront OBJ; the renderer picks the
// loader) or a primitive, placed in the body frame and scaled in its own frame (URDF <mesh scale>, the TOML
// `scale` key: a file in millimetres takes 0.001). Lengths in metres, colours linear RGB 0..1.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "base/pose.hpp"

namespace arkin::kinematics {

enum class VisualShape : std::uint8_t { kMesh, kBox, kCylinder, kSphere };

struct VisualGeometry {
  VisualShape shape = VisualShape::kMesh;
  std::string file;                                 // kMesh: resolved path (no package:// left)
  Eigen::Vector3d size = Eigen::Vector3d::Zero();   // box: full extents; cylinder: radius, length, -; sphere: radius
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  // file units to metres, per axis of the shape's frame
  Pose3 T_body_visual = Pose3::identity();          // shape frame in the body frame (cylinders along its z)
  std::array<float, 3> color{0.8f, 0.8f, 0.8f};     // used when has_color, otherwise the file's own colours
  bool has_color = false;
  // A <collision> mesh: not drawn; its bounds fit the body's interference capsule (kinematics/link_proxies.hpp)
  // when the body gives no radius and no collision primitives.
  bool collision_only = false;
  std::string where;  // "robot.urdf: link \"forearm\"" for error messages
};

}  // namespace arkin::kinematics
