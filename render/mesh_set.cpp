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

bool MeshSetBuilder::add_mesh(const Mesh& description, std::span<const MeshVertex> vertices,
                              std::span<const MeshTriangle> triangles) {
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
  const bool extend_last =
      meshes_.size() + 1 > capacity_.max_meshes && !meshes_.empty() && draws_alike(meshes_.back(), description);
  if (meshes_.size() + 1 > capacity_.max_meshes && !extend_last) {
    error_ = "model too large: " + std::to_string(meshes_.size() + 1) + " shapes, capacity " +
             std::to_string(capacity_.max_meshes);
    return false;
  }
  if (description.body >= limits::kMaxBodies) {
    error_ =
        "body index " + std::to_string(description.body) + " beyond capacity " + std::to_string(limits::kMaxBodies);
    return false;
  }
  if (vertices.empty() || triangles.empty()) {
    return true;  // nothing to draw: not an error
  }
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
  meshes_.push_back(mesh);
  return true;
}

MeshSet MeshSetBuilder::build() {
  MeshSet set;
  const std::size_t vertex_bytes = vertices_.size() * sizeof(MeshVertex);
  const std::size_t triangle_bytes = triangles_.size() * sizeof(MeshTriangle);
  const std::size_t mesh_bytes = meshes_.size() * sizeof(Mesh);
  constexpr std::size_t kAlign = alignof(std::max_align_t);
  auto round_up = [](std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; };
  const std::size_t total = round_up(vertex_bytes) + round_up(triangle_bytes) + round_up(mesh_bytes);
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
  set.vertex_count_ = vertices_.size();
  set.triangle_count_ = triangles_.size();
  set.mesh_count_ = meshes_.size();
  set.arena_bytes_ = total;
  for (const Mesh& m : meshes_) {
    set.body_count_ = std::max(set.body_count_, int{m.body} + 1);
  }
  vertices_.clear();
  triangles_.clear();
  meshes_.clear();
  error_.clear();
  merged_meshes_ = 0;
  return set;
}

}  // namespace arkin::render
