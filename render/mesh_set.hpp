// MeshSet: the immutable triangle geometry of a scene (robot links, markers, props), built at start-up.
//
// Every vertex, triangle and mesh record lives in one arena allocated once by MeshSetBuilder::build();
// nothing grows afterwards. Positions are in the owning body's frame (metres), normals are unit vectors
// in the same frame, colours are linear 0..1 RGB. A mesh belongs to one body; at draw time each body gets
// its own pose T_cam_body.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "render/limits.hpp"

namespace arkin::render {

struct MeshVertex {
  float position[3] = {0, 0, 0};
  float normal[3] = {0, 0, 1};
  float color[3] = {0.8f, 0.8f, 0.8f};  // diffuse colour (Material.diffuseColor or a Color node)
};

// Indices are absolute (into MeshSet::vertices()).
struct MeshTriangle {
  std::uint32_t v[3] = {0, 0, 0};
};

struct Mesh {
  std::uint32_t first_vertex = 0;
  std::uint32_t vertex_count = 0;
  std::uint32_t first_triangle = 0;
  std::uint32_t triangle_count = 0;
  std::uint16_t body = 0;
  // VRML `solid`: back faces may be culled. Triangles are stored counter-clockwise seen from the front.
  bool solid = true;
  float emissive[3] = {0, 0, 0};
  float transparency = 0.0f;  // 0 opaque .. 1 invisible (VRML Material.transparency)
  // Axis-aligned bounds in the body frame (metres).
  float bounds_min[3] = {0, 0, 0};
  float bounds_max[3] = {0, 0, 0};
};

struct MeshCapacity {
  std::size_t max_vertices = limits::kMaxVertices;
  std::size_t max_triangles = limits::kMaxTriangles;
  std::size_t max_meshes = limits::kMaxMeshes;
};

class MeshSet {
 public:
  MeshSet() = default;
  MeshSet(MeshSet&&) noexcept = default;
  MeshSet& operator=(MeshSet&&) noexcept = default;

  [[nodiscard]] std::span<const MeshVertex> vertices() const noexcept { return {vertices_, vertex_count_}; }
  [[nodiscard]] std::span<const MeshTriangle> triangles() const noexcept { return {triangles_, triangle_count_}; }
  [[nodiscard]] std::span<const Mesh> meshes() const noexcept { return {meshes_, mesh_count_}; }
  // One more than the largest body index used (0 when empty).
  [[nodiscard]] int body_count() const noexcept { return body_count_; }
  // Bytes of the one arena (vertices, triangles, mesh records): the static mesh store's memory.
  [[nodiscard]] std::size_t memory_bytes() const noexcept { return arena_bytes_; }

 private:
  friend class MeshSetBuilder;
  std::unique_ptr<std::byte[]> arena_;
  MeshVertex* vertices_ = nullptr;
  MeshTriangle* triangles_ = nullptr;
  Mesh* meshes_ = nullptr;
  std::size_t vertex_count_ = 0;
  std::size_t triangle_count_ = 0;
  std::size_t mesh_count_ = 0;
  std::size_t arena_bytes_ = 0;
  int body_count_ = 0;
};

// Start-up only: collects meshes (allocating freely) and freezes them into one MeshSet arena.
class MeshSetBuilder {
 public:
  explicit MeshSetBuilder(MeshCapacity capacity = {}) : capacity_(capacity) {}

  // Appends a mesh. `triangles` index into `vertices` (local indices). Returns false and sets error()
  // ("model too large: N triangles, capacity M") when a capacity would be exceeded; counts keep growing
  // so the message states what the whole model needed up to that point. When the mesh records are all
  // used, a mesh drawn like the last one (same body, solid, emissive, transparency) is appended to it
  // instead (CAD files repeat one material over thousands of shapes); only a new look needs a new record.
  bool add_mesh(const Mesh& description, std::span<const MeshVertex> vertices, std::span<const MeshTriangle> triangles);

  [[nodiscard]] const std::string& error() const noexcept { return error_; }
  [[nodiscard]] std::size_t vertex_count() const noexcept { return vertices_.size(); }
  [[nodiscard]] std::size_t triangle_count() const noexcept { return triangles_.size(); }
  [[nodiscard]] std::size_t mesh_count() const noexcept { return meshes_.size(); }
  [[nodiscard]] const MeshCapacity& capacity() const noexcept { return capacity_; }
  // Meshes appended to the previous record because the records were all used (see add_mesh).
  [[nodiscard]] std::size_t merged_mesh_count() const noexcept { return merged_meshes_; }

  // Copies everything into one arena. The builder may be reused afterwards (it is emptied).
  MeshSet build();

 private:
  MeshCapacity capacity_;
  std::vector<MeshVertex> vertices_;
  std::vector<MeshTriangle> triangles_;
  std::vector<Mesh> meshes_;
  std::string error_;
  std::size_t merged_meshes_ = 0;
};

}  // namespace arkin::render
