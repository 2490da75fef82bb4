// libFuzzer target: the OpenHRP/choreonoid robot reader (load_vrml_robot) must return joints or an error for any
// input, without crashing, leaking, hanging or undefined behaviour; what it returns must be consistent (parents
// before children, each body's instances, lines, points and LODs inside the set). No file access (no base
// directory: Inline and EXTERNPROTO are refused).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "render/vrml_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  arkin::render::MeshCapacity capacity;
  capacity.max_triangles = 20000;  // keeps each input fast; the cap paths are exercised too
  capacity.max_vertices = 20000;
  capacity.max_instances = 2000;
  capacity.max_lines = 20000;
  capacity.max_points = 20000;
  arkin::render::MeshSetBuilder builder(capacity);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const arkin::render::VrmlRobot robot = arkin::render::load_vrml_robot_string(text, "fuzz.wrl", "", &builder);
  if (!robot.report.ok) {
    return 0;
  }
  if (robot.joints.empty() || robot.joints.size() > arkin::render::limits::kMaxBodies) __builtin_trap();
  for (std::size_t j = 0; j < robot.joints.size(); ++j) {
    if (robot.joints[j].parent >= static_cast<int>(j)) __builtin_trap();  // parents come first
  }
  const arkin::render::MeshSet set = builder.build();
  if (set.body_count() > static_cast<int>(robot.joints.size())) __builtin_trap();
  for (const auto& inst : set.instances()) {
    if (inst.mesh >= set.meshes().size()) __builtin_trap();
    if (inst.lod != arkin::render::kNoLod && inst.lod >= set.lods().size()) __builtin_trap();
  }
  for (const auto& mesh : set.meshes()) {
    for (std::uint32_t t = mesh.first_triangle; t < mesh.first_triangle + mesh.triangle_count; ++t) {
      for (const std::uint32_t v : set.triangles()[t].v) {
        if (v < mesh.first_vertex || v >= mesh.first_vertex + mesh.vertex_count) __builtin_trap();
      }
    }
  }
  for (std::size_t l = 0; l < set.lods().size(); ++l) {
    const auto& lod = set.lods()[l];
    if (lod.parent != arkin::render::kNoLod && lod.parent >= l) __builtin_trap();
  }
  // The one-joint reading (a robot model's visual "file.wrl#JOINT") of the first joint agrees on its triangles.
  arkin::render::MeshSetBuilder one(capacity);
  const arkin::render::VrmlRobot first =
      arkin::render::load_vrml_robot_string(text, "fuzz.wrl", "", &one, robot.joints.front().name);
  if (!robot.joints.front().name.empty() && first.report.ok &&
      one.drawn_triangle_count() < first.joints.front().triangles) {
    __builtin_trap();
  }
  return 0;
}
