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
    const arkin::render::MeshSet set = builder.build();
    if (set.vertices().size() != 3 * set.triangles().size()) {
      __builtin_trap();
    }
  }
  return 0;
}
