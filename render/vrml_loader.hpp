// VRML97 (ISO/IEC 14772, "#VRML V2.0 utf8") geometry loader, start-up only.
//
// Reads Transform (translation, rotation, scale, center, scaleOrientation) / Group hierarchies, DEF/USE,
// Shape + Appearance/Material (diffuseColor, emissiveColor, transparency), IndexedFaceSet (polygons of
// any size, non-convex ones ear-clipped, ccw, solid, convex, normals per vertex or per face, creaseAngle,
// colours per vertex or per face), Box, Cylinder, Cone, Sphere and Inline (url relative to the including
// file), Switch (whichChoice), Collision (children, not the proxy), LOD (level 0), Anchor and Billboard
// (children), Extrusion (tessellated), PROTO / EXTERNPROTO instances (expanded: IS bindings, defaults, nested PROTOs;
// fixed caps in render/limits.hpp). Every other node (Script, Text, lights, viewpoints, textures ...) is skipped with
// one warning per node type. Geometry lands in the builder in the file's root frame (metres), all shapes
// on body `body`. Errors name "file:line:column: problem"; VRML 1.0 and truncated files are errors. The
// header may follow a byte order mark and blanks; a part Inlined from a file with a header may have none.
#pragma once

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

}  // namespace arkin::render
