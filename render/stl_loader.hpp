// STL geometry loader (binary and ASCII; what URDF meshes use), start-up only.
// Triangles keep the file's winding (counter-clockwise seen from outside, per the STL convention) and get
// flat normals from that winding; stored facet normals are ignored (exporters often write zeros). Corners
// equal in position and normal are merged into one vertex (coplanar facets share their corners).
// `scale` converts file units to metres (URDF <mesh scale>); all triangles go to one mesh on `body`.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "base/pose.hpp"
#include "render/mesh_set.hpp"
#include "render/vrml_loader.hpp"  // LoadReport

namespace arkin::render {

struct StlOptions {
  std::uint16_t body = 0;
  float scale = 1.0f;
  float color[3] = {0.8f, 0.8f, 0.8f};
  Pose3 T_body_file = Pose3::identity();  // places the (scaled) file frame in the body frame
};

LoadReport load_stl_file(const std::string& path, MeshSetBuilder& builder, const StlOptions& options = {});
// `display_name` names the bytes in messages.
LoadReport load_stl_bytes(std::span<const std::uint8_t> bytes, const std::string& display_name, MeshSetBuilder& builder,
                          const StlOptions& options = {});

}  // namespace arkin::render
