// libFuzzer target: the STL loader (binary and ASCII) on arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <span>

#include "render/stl_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  arkin::render::MeshCapacity capacity;
  capacity.max_triangles = 20000;
  capacity.max_vertices = 60000;
  arkin::render::MeshSetBuilder builder(capacity);
  const auto report = arkin::render::load_stl_bytes(std::span<const std::uint8_t>(data, size), "fuzz.stl", builder);
  if (report.ok) {
    // Corners are merged (by position and normal): at most three vertices a triangle, every index inside its mesh.
    const arkin::render::MeshSet set = builder.build();
    if (set.vertices().size() > 3 * set.triangles().size()) __builtin_trap();
    for (const arkin::render::Mesh& mesh : set.meshes()) {
      for (std::uint32_t t = 0; t < mesh.triangle_count; ++t) {
        for (const std::uint32_t v : set.triangles()[mesh.first_triangle + t].v) {
          if (v >= mesh.vertex_count) __builtin_trap();
        }
      }
    }
  }
  return 0;
}
