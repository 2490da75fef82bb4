// libFuzzer target: the VRML97 loader must return a mesh set or an error for any input, without crashing,
// leaking, hanging or undefined behaviour. Inline is refused (no base directory): no file access.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "render/vrml_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  arkin::render::MeshCapacity capacity;
  capacity.max_triangles = 20000;  // keeps each input fast; the cap path is exercised too
  capacity.max_vertices = 20000;
  arkin::render::MeshSetBuilder builder(capacity);
  const auto report = arkin::render::load_vrml_string(std::string_view(reinterpret_cast<const char*>(data), size),
                                                      "fuzz.wrl", "", builder);
  if (report.ok) {
    const arkin::render::MeshSet set = builder.build();
    for (const auto& t : set.triangles()) {
      for (std::uint32_t v : t.v) {
        if (v >= set.vertices().size()) {
          __builtin_trap();  // a triangle pointing outside the arena is a loader bug
        }
      }
    }
  }
  return 0;
}
