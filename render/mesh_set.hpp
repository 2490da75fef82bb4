// MeshSet: the immutable triangle geometry of a scene (robot links, markers, props), built at start-up.
//
// Every vertex, triangle, mesh and instance record lives in one arena allocated once by MeshSetBuilder::build();
// nothing grows afterwards. Positions are in the mesh's frame (metres), normals are unit vectors in the same
// frame, colours are linear 0..1 RGB. What is drawn are the instances: (mesh, body, transform, colour). A mesh's
// first instance is its body's frame as stored (identity); a VRML USE of a stored geometry adds an instance
// instead of a copy. At draw time each body gets its own pose T_cam_body.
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
  std::uint16_t body = 0;  // the body of its first instance
  // VRML `solid`: back faces may be culled. Triangles are stored counter-clockwise seen from the front.
  bool solid = true;
  float emissive[3] = {0, 0, 0};
  float transparency = 0.0f;  // 0 opaque .. 1 invisible (VRML Material.transparency)
  // Axis-aligned bounds in the body frame (metres).
  float bounds_min[3] = {0, 0, 0};
  float bounds_max[3] = {0, 0, 0};
};

inline constexpr std::uint16_t kNoLod = 0xFFFF;

// One drawn copy of a stored mesh: p_body = linear * p_mesh + translation (linear row-major, any affine map:
// rotation, scale, mirror), drawn on `body`. `override_color` replaces the vertices' colours (a USE of a
// geometry under another Material). `lod` / `lod_level`: drawn only while that LOD node picks that level.
struct MeshInstance {
  std::uint32_t mesh = 0;
  std::uint16_t body = 0;
  std::uint16_t lod = kNoLod;
  std::uint16_t lod_level = 0;
  bool identity = true;   // linear = I, translation = 0
  bool rigid = true;      // linear is a rotation (normals keep their length)
  bool mirrored = false;  // det(linear) < 0: the winding flips
  bool override_color = false;
  float color[3] = {0.8f, 0.8f, 0.8f};
  float linear[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  float translation[3] = {0, 0, 0};
};

// A VRML LOD node of more than one level: per frame, level i is drawn when range[i-1] <= d < range[i] (d: the
// camera's distance to `center` divided by `scale`, the LOD's units; level 0 below range[0], the last level
// beyond), and only while its parent LOD, if any, draws `parent_level`. Lods come after their parents.
struct MeshLod {
  float center[3] = {0, 0, 0};  // body frame
  float scale = 1.0f;
  std::uint16_t body = 0;
  std::uint16_t parent = kNoLod;
  std::uint16_t parent_level = 0;
  std::uint16_t level_count = 1;
  float range[limits::kMaxLodLevels - 1] = {};  // level_count - 1 ascending entries
};

// A line segment (VRML IndexedLineSet) or a point (PointSet) in its body's frame: drawn 1 px wide, unlit, in
// its colours (the Color node's, else Material.emissiveColor, else white), depth-tested against the triangles.
struct MeshLine {
  float a[3] = {0, 0, 0};
  float b[3] = {0, 0, 0};
  float color_a[3] = {1, 1, 1};
  float color_b[3] = {1, 1, 1};
  std::uint16_t body = 0;
  std::uint16_t lod = kNoLod;
  std::uint16_t lod_level = 0;
};
struct MeshPoint {
  float p[3] = {0, 0, 0};
  float color[3] = {1, 1, 1};
  std::uint16_t body = 0;
  std::uint16_t lod = kNoLod;
  std::uint16_t lod_level = 0;
};

struct MeshCapacity {
  std::size_t max_vertices = limits::kMaxVertices;
  std::size_t max_triangles = limits::kMaxTriangles;
  std::size_t max_meshes = limits::kMaxMeshes;
  std::size_t max_instances = limits::kMaxInstances;
  std::size_t max_drawn_triangles = limits::kMaxDrawnTriangles;
  std::size_t max_lines = limits::kMaxLineSegments;
  std::size_t max_points = limits::kMaxPoints;
  std::size_t max_lods = limits::kMaxLods;
};

class MeshSet {
 public:
  MeshSet() = default;
  MeshSet(MeshSet&&) noexcept = default;
  MeshSet& operator=(MeshSet&&) noexcept = default;

  [[nodiscard]] std::span<const MeshVertex> vertices() const noexcept { return {vertices_, vertex_count_}; }
  [[nodiscard]] std::span<const MeshTriangle> triangles() const noexcept { return {triangles_, triangle_count_}; }
  [[nodiscard]] std::span<const Mesh> meshes() const noexcept { return {meshes_, mesh_count_}; }
  [[nodiscard]] std::span<const MeshInstance> instances() const noexcept { return {instances_, instance_count_}; }
  [[nodiscard]] std::span<const MeshLine> lines() const noexcept { return {lines_, line_count_}; }
  [[nodiscard]] std::span<const MeshPoint> points() const noexcept { return {points_, point_count_}; }
  [[nodiscard]] std::span<const MeshLod> lods() const noexcept { return {lods_, lod_count_}; }
  // Triangles drawn: every instance's mesh counted (triangles() holds each stored mesh once).
  [[nodiscard]] std::size_t drawn_triangle_count() const noexcept { return drawn_triangles_; }
  // One more than the largest body index used (0 when empty).
  [[nodiscard]] int body_count() const noexcept { return body_count_; }
  // Bytes of the one arena (vertices, triangles, mesh and instance records): the static mesh store's memory.
  [[nodiscard]] std::size_t memory_bytes() const noexcept { return arena_bytes_; }

 private:
  friend class MeshSetBuilder;
  std::unique_ptr<std::byte[]> arena_;
  MeshVertex* vertices_ = nullptr;
  MeshTriangle* triangles_ = nullptr;
  Mesh* meshes_ = nullptr;
  MeshInstance* instances_ = nullptr;
  MeshLine* lines_ = nullptr;
  MeshPoint* points_ = nullptr;
  MeshLod* lods_ = nullptr;
  std::size_t lod_count_ = 0;
  std::size_t line_count_ = 0;
  std::size_t point_count_ = 0;
  std::size_t vertex_count_ = 0;
  std::size_t triangle_count_ = 0;
  std::size_t mesh_count_ = 0;
  std::size_t instance_count_ = 0;
  std::size_t drawn_triangles_ = 0;
  std::size_t arena_bytes_ = 0;
  int body_count_ = 0;
};

// Start-up only: collects meshes (allocating freely) and freezes them into one MeshSet arena.
class MeshSetBuilder {
 public:
  explicit MeshSetBuilder(MeshCapacity capacity = {}) : capacity_(capacity) {}

  // Appends a mesh and its first instance (identity, on description.body). `triangles` index into `vertices`
  // (local indices). Returns false and sets error() ("model too large: N triangles, capacity M") when a
  // capacity would be exceeded; counts keep growing so the message states what the whole model needed up to
  // that point. When the mesh records are all used, a mesh drawn like the last one (same body, solid, emissive,
  // transparency) is appended to it instead, if that one is drawn once (CAD files repeat one material over
  // thousands of shapes); only a new look needs a new record.
  // `lod` / `lod_level`: the first instance's LOD level (see MeshInstance).
  bool add_mesh(const Mesh& description, std::span<const MeshVertex> vertices, std::span<const MeshTriangle> triangles,
                std::uint16_t lod = kNoLod, std::uint16_t lod_level = 0);
  // The mesh record the last add_mesh created, or kNotInstanceable when it joined an earlier record or added
  // nothing (an empty mesh): such geometry cannot be instanced, it is added again instead.
  static constexpr std::uint32_t kNotInstanceable = 0xFFFFFFFFu;
  [[nodiscard]] std::uint32_t last_mesh() const noexcept { return last_mesh_; }
  // Draws stored mesh `instance.mesh` again. False with error() beyond max_instances ("model too large: N
  // instances, capacity M") or max_drawn_triangles, or for a mesh index that is not a record.
  bool add_instance(const MeshInstance& instance);
  // A segment or a point; false with error() beyond max_lines / max_points ("model too large: N line segments,
  // capacity M") or for a body beyond limits::kMaxBodies.
  bool add_line(const MeshLine& line);
  bool add_point(const MeshPoint& point);
  // A LOD record; its index is lod_count() before the call. False with error() beyond max_lods, or for a parent
  // that is not an earlier record or levels outside 2..kMaxLodLevels.
  bool add_lod(const MeshLod& lod);

  [[nodiscard]] const std::string& error() const noexcept { return error_; }
  [[nodiscard]] std::size_t vertex_count() const noexcept { return vertices_.size(); }
  [[nodiscard]] std::size_t triangle_count() const noexcept { return triangles_.size(); }
  [[nodiscard]] std::size_t mesh_count() const noexcept { return meshes_.size(); }
  [[nodiscard]] std::size_t instance_count() const noexcept { return instances_.size(); }
  [[nodiscard]] std::size_t line_count() const noexcept { return lines_.size(); }
  [[nodiscard]] std::size_t point_count() const noexcept { return points_.size(); }
  [[nodiscard]] std::size_t lod_count() const noexcept { return lods_.size(); }
  [[nodiscard]] std::size_t drawn_triangle_count() const noexcept { return drawn_triangles_; }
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
  std::vector<MeshInstance> instances_;
  std::vector<std::uint32_t> instances_of_mesh_;
  std::vector<MeshLine> lines_;
  std::vector<MeshPoint> points_;
  std::vector<MeshLod> lods_;
  std::string error_;
  std::size_t merged_meshes_ = 0;
  std::size_t drawn_triangles_ = 0;
  std::uint32_t last_mesh_ = kNotInstanceable;
  bool check_drawn(std::size_t more);
  bool check_body(std::uint16_t body);
};

}  // namespace arkin::render
