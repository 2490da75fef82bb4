// VRML97 (ISO/IEC 14772, "#VRML V2.0 utf8") geometry loader, start-up only.
//
// Reads Transform (translation, rotation, scale, center, scaleOrientation) / Group hierarchies, DEF/USE,
// Shape + Appearance/Material (diffuseColor, emissiveColor, transparency), IndexedFaceSet (polygons of
// any size, non-convex ones ear-clipped, ccw, solid, convex, normals per vertex or per face, creaseAngle,
// colours per vertex or per face), Box, Cylinder, Cone, Sphere and Inline (url relative to the including
// file), IndexedLineSet and PointSet (as segments and points), Switch (whichChoice), Collision (children, not the
// proxy), LOD (every level, chosen per frame by the renderer), Anchor and Billboard
// (children), Extrusion (tessellated), PROTO / EXTERNPROTO instances (expanded: IS bindings, defaults, nested PROTOs;
// fixed caps in render/limits.hpp). Every other node (Script, Text, lights, viewpoints, textures ...) is skipped with
// one warning per node type. Geometry lands in the builder in the file's root frame (metres), all shapes
// on body `body`. Errors name "file:line:column: problem"; VRML 1.0 and truncated files are errors. The
// header may follow a byte order mark and blanks; a part Inlined from a file with a header may have none.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "base/pose.hpp"
#include "render/mesh_set.hpp"

namespace arkin::render {

struct LoadReport {
  bool ok = false;
  std::string error;                  // "file:line:column: problem" when !ok
  std::vector<std::string> warnings;  // one per skipped node type, per file
};

// `T_body_file` places the file's root frame in the body frame (e.g. a URDF/TOML visual origin); `scale`
// (> 0, e.g. 0.001 for a file in millimetres) applies in the file's frame first.
LoadReport load_vrml_file(const std::string& path, MeshSetBuilder& builder, std::uint16_t body = 0,
                          const Pose3& T_body_file = Pose3::identity(), double scale = 1.0);

// `display_name` names the text in messages; Inline urls resolve against `base_directory`
// (empty: Inline nodes are refused with an error, e.g. for fuzzing).
LoadReport load_vrml_string(std::string_view text, const std::string& display_name, const std::string& base_directory,
                            MeshSetBuilder& builder, std::uint16_t body = 0,
                            const Pose3& T_body_file = Pose3::identity(), double scale = 1.0);

// An OpenHRP / choreonoid model (VRML97 with the Humanoid, Joint and Segment PROTOs): the Joint tree with
// each Joint's fields and its Segments' inertia, and, when `builder` is given, each Joint's geometry (the
// Shapes of its Segments and any Shape directly under it) on body = the joint's index, in the joint frame.
struct VrmlJoint {
  std::string name;                                 // the Joint's DEF name, else its `name` field
  std::string type;                                 // jointType: "rotate", "slide", "fixed", "free" (as written)
  int id = -1;                                      // jointId
  int parent = -1;                                  // index into VrmlRobot::joints; -1: attached to the file's root
  Pose3 T_parent_joint = Pose3::identity();         // the joint frame in the parent joint's frame (q = 0)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // jointAxis (a vector, or "X" / "Y" / "Z")
  std::vector<double> ulimit, llimit, uvlimit, lvlimit;
  double mass = 0.0;  // Segments: summed mass; centre of mass and inertia of the first Segment
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();
  Eigen::Matrix3d moments_of_inertia = Eigen::Matrix3d::Zero();
  int segments = 0;
  std::size_t triangles = 0;  // geometry added to the builder for this joint
};

struct VrmlRobot {
  LoadReport report;
  std::vector<VrmlJoint> joints;  // parents before children
};

// At most limits::kMaxBodies joints (each is a body of the mesh set). `only_joint` not empty: only that
// joint's geometry is added, on body 0 (a robot model's visual "file.wrl#JOINT").
VrmlRobot load_vrml_robot(const std::string& path, MeshSetBuilder* builder = nullptr,
                          const std::string& only_joint = {});
// The same from text; `display_name` names it in messages, Inline and EXTERNPROTO urls resolve against
// `base_directory` (empty: refused, e.g. for fuzzing).
VrmlRobot load_vrml_robot_string(std::string_view text, const std::string& display_name,
                                 const std::string& base_directory, MeshSetBuilder* builder = nullptr,
                                 const std::string& only_joint = {});

}  // namespace arkin::render
