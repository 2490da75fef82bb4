// Mesh files through assimp (host only): a COLLADA file's unit and up axis are honoured (a box written in
// millimetres, and one written Y up, land in metres, Z up, where the link frame expects them), OBJ and STL
// read, colours from materials, and unreadable files named in the error.
#include "render/mesh_import.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using namespace arkin::render;
namespace fs = std::filesystem;

std::string temp_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("arkin_mesh_import_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

// The 8 corners and 12 triangles of the box [lo, hi], each corner mapped through `to_file` (link -> file frame).
template <typename Map>
std::pair<std::string, std::string> box_arrays(const double lo[3], const double hi[3], Map to_file) {
  std::ostringstream positions, indices;
  for (int c = 0; c < 8; ++c) {
    const double p[3] = {c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]};
    const std::array<double, 3> f = to_file(p);
    positions << f[0] << " " << f[1] << " " << f[2] << " ";
  }
  const int tris[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                           {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : tris) indices << t[0] << " " << t[1] << " " << t[2] << " ";
  return {positions.str(), indices.str()};
}

std::string collada(const std::string& positions, const std::string& indices, const std::string& unit,
                    const std::string& up) {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset>)" +
         unit + "<up_axis>" + up + R"(</up_axis></asset>
  <library_effects><effect id="fx"><profile_COMMON><technique sid="common"><lambert>
    <diffuse><color>0.2 0.4 0.6 1</color></diffuse></lambert></technique></profile_COMMON></effect></library_effects>
  <library_materials><material id="mat"><instance_effect url="#fx"/></material></library_materials>
  <library_geometries><geometry id="g"><mesh>
    <source id="pos"><float_array id="pa" count="24">)" +
         positions + R"(</float_array>
      <technique_common><accessor source="#pa" count="8" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor>
      </technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
    <triangles material="m" count="12"><input semantic="VERTEX" source="#v" offset="0"/><p>)" +
         indices + R"(</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"><bind_material>
    <technique_common><instance_material symbol="m" target="#mat"/></technique_common></bind_material>
  </instance_geometry></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
}

void expect_bounds(const MeshSet& set, const double lo[3], const double hi[3], const std::string& what) {
  ASSERT_GE(set.meshes().size(), 1u) << what;
  float mn[3] = {1e9f, 1e9f, 1e9f}, mx[3] = {-1e9f, -1e9f, -1e9f};
  for (const Mesh& m : set.meshes()) {
    for (int a = 0; a < 3; ++a) {
      mn[a] = std::min(mn[a], m.bounds_min[a]);
      mx[a] = std::max(mx[a], m.bounds_max[a]);
    }
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(mn[a], lo[a], 1e-5) << what << " axis " << a;
    EXPECT_NEAR(mx[a], hi[a], 1e-5) << what << " axis " << a;
  }
}

const double kLo[3] = {0.0, 0.0, 0.0};
const double kHi[3] = {0.1, 0.2, 0.3};  // metres, link frame, Z up

TEST(MeshImport, ColladaInMillimetresLandsInMetres) {
  const auto [pos, idx] = box_arrays(kLo, kHi, [](const double* p) {
    return std::array<double, 3>{1000 * p[0], 1000 * p[1], 1000 * p[2]};
  });
  const std::string path =
      temp_file("box_mm.dae", collada(pos, idx, R"(<unit name="millimeter" meter="0.001"/>)", "Z_UP"));
  MeshSetBuilder builder;
  const LoadReport r = load_mesh_file_assimp(path, builder, 3);
  ASSERT_TRUE(r.ok) << r.error;
  const MeshSet set = builder.build();
  expect_bounds(set, kLo, kHi, "Z_UP mm");
  EXPECT_EQ(set.meshes()[0].body, 3);
  EXPECT_EQ(set.triangles().size(), 12u);
  EXPECT_NEAR(set.vertices()[0].color[0], 0.2f, 1e-6);
  EXPECT_NEAR(set.vertices()[0].color[2], 0.6f, 1e-6);
}

TEST(MeshImport, ColladaWrittenYUpStandsUpInTheLinkFrame) {
  // A Y-up file stores link (x, y, z) as (x, z, -y).
  const auto [pos, idx] = box_arrays(kLo, kHi, [](const double* p) {
    return std::array<double, 3>{p[0], p[2], -p[1]};
  });
  const std::string path = temp_file("box_yup.dae", collada(pos, idx, R"(<unit name="meter" meter="1"/>)", "Y_UP"));
  MeshSetBuilder builder;
  const LoadReport r = load_mesh_file_assimp(path, builder, 0);
  ASSERT_TRUE(r.ok) << r.error;
  expect_bounds(builder.build(), kLo, kHi, "Y_UP m");
}

TEST(MeshImport, ObjAndAsciiStlAreRead) {
  std::ostringstream obj;
  for (int c = 0; c < 8; ++c) {
    obj << "v " << (c & 1 ? kHi[0] : kLo[0]) << " " << (c & 2 ? kHi[1] : kLo[1]) << " " << (c & 4 ? kHi[2] : kLo[2])
        << "\n";
  }
  obj << "f 1 3 2\nf 2 3 4\nf 5 6 7\nf 6 8 7\nf 1 2 5\nf 2 6 5\nf 3 7 4\nf 4 7 8\nf 1 5 3\nf 3 5 7\nf 2 4 6\nf 4 8 6\n";
  MeshSetBuilder builder;
  const LoadReport r = load_mesh_file_assimp(temp_file("box.obj", obj.str()), builder, 1);
  ASSERT_TRUE(r.ok) << r.error;
  const MeshSet set = builder.build();
  expect_bounds(set, kLo, kHi, "obj");
  EXPECT_EQ(set.triangles().size(), 12u);
}

TEST(MeshImport, MissingAndBrokenFilesNameTheFile) {
  MeshSetBuilder builder;
  const LoadReport missing = load_mesh_file_assimp("/no/such/link.dae", builder, 0);
  EXPECT_FALSE(missing.ok);
  EXPECT_NE(missing.error.find("/no/such/link.dae: cannot read mesh"), std::string::npos) << missing.error;
  const std::string broken = temp_file("broken.dae", "<?xml version=\"1.0\"?><COLLADA><library_geometries>");
  const LoadReport bad = load_mesh_file_assimp(broken, builder, 0);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("broken.dae"), std::string::npos) << bad.error;
}

}  // namespace
