// Mesh files through assimp (host only: target arkin::render_assimp): COLLADA (.dae), Wavefront (.obj), STL
// and whatever else assimp reads. Start-up only. The whole node tree is flattened into the file's root
// frame, with the file's own unit and up axis applied (COLLADA <unit meter="0.001">, <up_axis>): assimp
// turns a COLLADA scene into metres, Y up, and this loader undoes the Y-up turn it adds for Z-up files,
// so a URDF's COLLADA mesh sits in its link frame as ROS draws it. Triangulated, one MeshSet mesh per
// assimp mesh instance; colours from the material's diffuse colour (or vertex colours); normals from the
// file, or smooth ones assimp makes. Errors name the file.
#pragma once

#include <cstdint>
#include <string>

#include "render/mesh_set.hpp"
#include "render/vrml_loader.hpp"  // LoadReport

namespace arkin::render {

LoadReport load_mesh_file_assimp(const std::string& path, MeshSetBuilder& builder, std::uint16_t body);

}  // namespace arkin::render
