// The robot's visual geometry as one MeshSet: each body's VRML97 or STL file (the model's `visual`),
// placed by its T_body_visual and tagged with the body index, so the renderer draws body b at
// T_cam_body[b]. Start-up only (reads files, allocates).
#pragma once

#include <string>
#include <vector>

#include "kinematics/robot_model.hpp"
#include "render/mesh_set.hpp"

namespace arkin::robot_meshes {

struct LoadResult {
  bool ok = false;
  std::string error;                  // "file:line:column: problem" of the first file that failed
  std::vector<std::string> warnings;  // skipped VRML node types, per file
};

// Appends every body's visual file to `builder`; bodies without one are skipped.
LoadResult load(const kinematics::RobotModel& model, render::MeshSetBuilder& builder);

}  // namespace arkin::robot_meshes
