#include "render/mesh_set.hpp"

#include <algorithm>
#include <cstring>
#include <new>

namespace arkin::render {
namespace {

bool draws_alike(const Mesh& a, const Mesh& b) {
  return a.body == b.body && a.solid == b.solid && a.transparency == b.transparency &&
         std::memcmp(a.emissive, b.emissive, sizeof a.emissive) == 0;
}

}  // namespace

bool MeshSetBuilder::check_drawn(std::size_t more) {
  if (drawn_triangles_ + more > capacity_.max_drawn_triangles) {
    error_ = "model too large: " + std::to_string(drawn_triangles_ + more) +
             " triangles drawn (instances counted), capacity " + std::to_string(capacity_.max_drawn_triangles);
    return false;
  }
  return true;
}

bool MeshSetBuilder::check_body(std::uint16_t body) {
  if (body >= limits::kMaxBodies) {
    error_ = "body index " + std::to_string(body) + " beyond capacity " + std::to_string(limits::kMaxBodies);
    return false;
  }
  return true;
}

bool MeshSetBuilder::add_line(const MeshLine& line) {
  if (!error_.empty() || !check_body(line.body)) {
    return false;
  }
  if (lines_.size() + 1 > capacity_.max_lines) {
    error_ = "model too large: " + std::to_string(lines_.size() + 1) + " line segments, capacity " +
             std::to_string(capacity_.max_lines);
    return false;
  }
  lines_.push_back(line);
  return true;
}

bool MeshSetBuilder::add_point(const MeshPoint& point) {
  if (!error_.empty() || !check_body(point.body)) {
    return false;
  }
  if (points_.size() + 1 > capacity_.max_points) {
    error_ = "model too large: " + std::to_string(points_.size() + 1) + " points, capacity " +
             std::to_string(capacity_.max_points);
    return false;
  }
  points_.push_back(point);
  return true;
}

bool MeshSetBuilder::add_lod(const MeshLod& lod) {
  if (!error_.empty() || !check_body(lod.body)) {
    return false;
  }
  if (lods_.size() + 1 > capacity_.max_lods) {
    error_ = "model too large: " + std::to_string(lods_.size() + 1) + " LOD nodes, capacity " +
             std::to_string(capacity_.max_lods);
    return false;
  }
  if ((lod.parent != kNoLod && lod.parent >= lods_.size()) || lod.level_count < 2 ||
      lod.level_count > limits::kMaxLodLevels) {
    error_ = "LOD with " + std::to_string(lod.level_count) + " levels (2.." + std::to_string(limits::kMaxLodLevels) +
             ") or an unknown parent";
    return false;
  }
  lods_.push_back(lod);
  return true;
}

bool MeshSetBuilder::add_instance(const MeshInstance& instance) {
  if (!error_.empty()) {
    return false;
  }
  if (instance.mesh >= meshes_.size()) {
    error_ = "instance of mesh " + std::to_string(instance.mesh) + ", which is not stored";
    return false;
  }
  if (!check_body(instance.body)) {
    return false;
  }
  if (instances_.size() + 1 > capacity_.max_instances) {
    error_ = "model too large: " + std::to_string(instances_.size() + 1) + " instances, capacity " +
             std::to_string(capacity_.max_instances);
    return false;
  }
  if (!check_drawn(meshes_[instance.mesh].triangle_count)) {
    return false;
  }
  drawn_triangles_ += meshes_[instance.mesh].triangle_count;
  instances_.push_back(instance);
  ++instances_of_mesh_[instance.mesh];
  return true;
}

bool MeshSetBuilder::add_mesh(const Mesh& description, std::span<const MeshVertex> vertices,
                              std::span<const MeshTriangle> triangles, std::uint16_t lod, std::uint16_t lod_level) {
  last_mesh_ = kNotInstanceable;
  if (!error_.empty()) {
    return false;
  }
  const std::size_t need_triangles = triangles_.size() + triangles.size();
  const std::size_t need_vertices = vertices_.size() + vertices.size();
  if (need_triangles > capacity_.max_triangles) {
    error_ = "model too large: " + std::to_string(need_triangles) + " triangles, capacity " +
             std::to_string(capacity_.max_triangles);
    return false;
  }
  if (need_vertices > capacity_.max_vertices) {
    error_ = "model too large: " + std::to_string(need_vertices) + " vertices, capacity " +
             std::to_string(capacity_.max_vertices);
    return false;
  }
  if (!check_drawn(triangles.size())) {
    return false;
  }
  // Only a record drawn once (its first, identity instance) may grow: every instance would draw the addition.
  const bool extend_last = meshes_.size() + 1 > capacity_.max_meshes && !meshes_.empty() &&
                           instances_of_mesh_.back() == 1 && draws_alike(meshes_.back(), description) &&
                           instances_.back().mesh == meshes_.size() - 1 && instances_.back().lod == lod &&
                           instances_.back().lod_level == lod_level;
  if (meshes_.size() + 1 > capacity_.max_meshes && !extend_last) {
    error_ = "model too large: " + std::to_string(meshes_.size() + 1) + " shapes, capacity " +
             std::to_string(capacity_.max_meshes);
    return false;
  }
  if (!check_body(description.body)) {
    return false;
  }
  if (vertices.empty() || triangles.empty()) {
    return true;  // nothing to draw: not an error
  }
  if (!extend_last && instances_.size() + 1 > capacity_.max_instances) {
    error_ = "model too large: " + std::to_string(instances_.size() + 1) + " instances, capacity " +
             std::to_string(capacity_.max_instances);
    return false;
  }
  drawn_triangles_ += triangles.size();
  if (extend_last) {
    Mesh& last = meshes_.back();
    const auto base = static_cast<std::uint32_t>(vertices_.size());
    for (const MeshVertex& v : vertices) {
      for (int a = 0; a < 3; ++a) {
        last.bounds_min[a] = std::min(last.bounds_min[a], v.position[a]);
        last.bounds_max[a] = std::max(last.bounds_max[a], v.position[a]);
      }
    }
    vertices_.insert(vertices_.end(), vertices.begin(), vertices.end());
    for (const MeshTriangle& t : triangles) {
      triangles_.push_back({{t.v[0] + base, t.v[1] + base, t.v[2] + base}});
    }
    last.vertex_count += static_cast<std::uint32_t>(vertices.size());
    last.triangle_count += static_cast<std::uint32_t>(triangles.size());
    ++merged_meshes_;
    return true;
  }
  Mesh mesh = description;
  mesh.first_vertex = static_cast<std::uint32_t>(vertices_.size());
  mesh.vertex_count = static_cast<std::uint32_t>(vertices.size());
  mesh.first_triangle = static_cast<std::uint32_t>(triangles_.size());
  mesh.triangle_count = static_cast<std::uint32_t>(triangles.size());
  for (int a = 0; a < 3; ++a) {
    mesh.bounds_min[a] = vertices[0].position[a];
    mesh.bounds_max[a] = vertices[0].position[a];
  }
  for (const MeshVertex& v : vertices) {
    for (int a = 0; a < 3; ++a) {
      mesh.bounds_min[a] = std::min(mesh.bounds_min[a], v.position[a]);
      mesh.bounds_max[a] = std::max(mesh.bounds_max[a], v.position[a]);
    }
  }
  vertices_.insert(vertices_.end(), vertices.begin(), vertices.end());
  for (const MeshTriangle& t : triangles) {
    MeshTriangle shifted;
    for (int k = 0; k < 3; ++k) {
      shifted.v[k] = t.v[k] + mesh.first_vertex;
    }
    triangles_.push_back(shifted);
  }
  last_mesh_ = static_cast<std::uint32_t>(meshes_.size());
  meshes_.push_back(mesh);
  MeshInstance first;
  first.mesh = last_mesh_;
  first.body = mesh.body;
  first.lod = lod;
  first.lod_level = lod_level;
  instances_.push_back(first);
  instances_of_mesh_.push_back(1);
  return true;
}

MeshSet MeshSetBuilder::build() {
  MeshSet set;
  const std::size_t vertex_bytes = vertices_.size() * sizeof(MeshVertex);
  const std::size_t triangle_bytes = triangles_.size() * sizeof(MeshTriangle);
  const std::size_t mesh_bytes = meshes_.size() * sizeof(Mesh);
  const std::size_t instance_bytes = instances_.size() * sizeof(MeshInstance);
  const std::size_t line_bytes = lines_.size() * sizeof(MeshLine);
  const std::size_t point_bytes = points_.size() * sizeof(MeshPoint);
  const std::size_t lod_bytes = lods_.size() * sizeof(MeshLod);
  constexpr std::size_t kAlign = alignof(std::max_align_t);
  auto round_up = [](std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; };
  const std::size_t total = round_up(vertex_bytes) + round_up(triangle_bytes) + round_up(mesh_bytes) +
                            round_up(instance_bytes) + round_up(line_bytes) + round_up(point_bytes) +
                            round_up(lod_bytes);
  set.arena_ = std::make_unique<std::byte[]>(total == 0 ? 1 : total);
  std::byte* cursor = set.arena_.get();
  set.vertices_ = ::new (cursor) MeshVertex[vertices_.size()];
  std::copy(vertices_.begin(), vertices_.end(), set.vertices_);
  cursor += round_up(vertex_bytes);
  set.triangles_ = ::new (cursor) MeshTriangle[triangles_.size()];
  std::copy(triangles_.begin(), triangles_.end(), set.triangles_);
  cursor += round_up(triangle_bytes);
  set.meshes_ = ::new (cursor) Mesh[meshes_.size()];
  std::copy(meshes_.begin(), meshes_.end(), set.meshes_);
  cursor += round_up(mesh_bytes);
  set.instances_ = ::new (cursor) MeshInstance[instances_.size()];
  std::copy(instances_.begin(), instances_.end(), set.instances_);
  cursor += round_up(instance_bytes);
  set.lines_ = ::new (cursor) MeshLine[lines_.size()];
  std::copy(lines_.begin(), lines_.end(), set.lines_);
  cursor += round_up(line_bytes);
  set.points_ = ::new (cursor) MeshPoint[points_.size()];
  std::copy(points_.begin(), points_.end(), set.points_);
  cursor += round_up(point_bytes);
  set.lods_ = ::new (cursor) MeshLod[lods_.size()];
  std::copy(lods_.begin(), lods_.end(), set.lods_);
  set.lod_count_ = lods_.size();
  set.line_count_ = lines_.size();
  set.point_count_ = points_.size();
  set.vertex_count_ = vertices_.size();
  set.triangle_count_ = triangles_.size();
  set.mesh_count_ = meshes_.size();
  set.instance_count_ = instances_.size();
  set.drawn_triangles_ = drawn_triangles_;
  set.arena_bytes_ = total;
  for (const MeshInstance& i : instances_) {
    set.body_count_ = std::max(set.body_count_, int{i.body} + 1);
  }
  for (const MeshLine& l : lines_) {
    set.body_count_ = std::max(set.body_count_, int{l.body} + 1);
  }
  for (const MeshPoint& p : points_) {
    set.body_count_ = std::max(set.body_count_, int{p.body} + 1);
  }
  for (const MeshLod& l : lods_) {
    set.body_count_ = std::max(set.body_count_, int{l.body} + 1);
  }
  vertices_.clear();
  triangles_.clear();
  meshes_.clear();
  instances_.clear();
  instances_of_mesh_.clear();
  lines_.clear();
  points_.clear();
  lods_.clear();
  error_.clear();
  merged_meshes_ = 0;
  drawn_triangles_ = 0;
  last_mesh_ = kNotInstanceable;
  return set;
}

}  // namespace arkin::render
