// RasterTarget: the renderer's per-frame workspace (the "Data" of the Model + Data split), allocated once
// at start-up: a depth buffer for the largest frame, a transformed-vertex buffer for the largest mesh
// set (its stored vertices: instances of a mesh reuse its range one after the other) and the instance plans. Drawing
// never allocates; a frame or mesh set beyond these capacities is a Status, not a regrow.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "base/status.hpp"
#include "render/limits.hpp"

namespace arkin::render {

// One mesh vertex after the per-frame transform: camera frame (metres), pixel, 1/z, lit colour (0..255).
struct ScreenVertex {
  float x = 0, y = 0, z = 0;
  float px = 0, py = 0;
  float inv_z = 0;
  float lit[3] = {0, 0, 0};
  std::uint32_t outcode = 0;  // which clip planes the vertex is outside of
};

// draw_meshes' per-instance plan of a frame. Trivially constructible on purpose: it sets the entries of the
// instances it has and leaves the rest untouched.
struct InstancePlan {
  bool draw;
  bool translucent;
  float opacity;
  float depth;  // camera z of the bounding box centre: the nearest-first order
};

class RasterTarget {
 public:
  // Start-up: allocates width*height depth values and `max_vertices` screen vertices.
  RasterTarget(int max_width, int max_height, std::size_t max_vertices = limits::kDefaultRasterVertices);

  [[nodiscard]] int max_width() const noexcept { return max_width_; }
  [[nodiscard]] int max_height() const noexcept { return max_height_; }
  [[nodiscard]] std::size_t max_vertices() const noexcept { return max_vertices_; }
  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }

  // Depth is stored as 1/z (1/metres, larger is nearer); cleared to 1/far. The buffer runs kDepthPadding
  // values past the last row, so a span's last group of pixels may read and rewrite a whole vector there.
  static constexpr int kDepthPadding = 3;
  [[nodiscard]] float* depth_row(int y) noexcept { return depth_.get() + static_cast<std::ptrdiff_t>(y) * width_; }
  [[nodiscard]] const float* depth_row(int y) const noexcept {
    return depth_.get() + static_cast<std::ptrdiff_t>(y) * width_;
  }
  [[nodiscard]] ScreenVertex* vertices() noexcept { return vertices_.get(); }
  // Per-frame plans of limits::kMaxInstances instances, their drawing order, and per mesh record the instance
  // whose transform its screen vertices hold (instances of one mesh share its vertex range, in turn).
  [[nodiscard]] InstancePlan* plans() noexcept { return plans_.get(); }
  [[nodiscard]] std::uint32_t* order() noexcept { return order_.get(); }
  [[nodiscard]] std::uint32_t* vertex_owner() noexcept { return vertex_owner_.get(); }
  // Per LOD record (limits::kMaxLods): the level drawn this frame, kNoLevel when the LOD itself is not drawn.
  static constexpr std::uint16_t kNoLevel = 0xFFFF;
  [[nodiscard]] std::uint16_t* lod_levels() noexcept { return lod_levels_.get(); }
  [[nodiscard]] const std::uint16_t* lod_levels() const noexcept { return lod_levels_.get(); }

  // Starts a frame of `width` x `height`: clears depth where the previous frame wrote (its dirty rectangle).
  Status begin_frame(int width, int height, float far_m) noexcept;
  // Grows the dirty rectangle (pixels whose depth was written this frame).
  void mark_dirty(int x0, int y0, int x1, int y1) noexcept {
    dirty_x0_ = x0 < dirty_x0_ ? x0 : dirty_x0_;
    dirty_y0_ = y0 < dirty_y0_ ? y0 : dirty_y0_;
    dirty_x1_ = x1 > dirty_x1_ ? x1 : dirty_x1_;
    dirty_y1_ = y1 > dirty_y1_ ? y1 : dirty_y1_;
  }
  [[nodiscard]] float clear_depth() const noexcept { return clear_depth_; }

 private:
  int max_width_;
  int max_height_;
  std::size_t max_vertices_;
  std::unique_ptr<float[]> depth_;
  std::unique_ptr<ScreenVertex[]> vertices_;
  std::unique_ptr<InstancePlan[]> plans_;
  std::unique_ptr<std::uint32_t[]> order_;
  std::unique_ptr<std::uint32_t[]> vertex_owner_;
  std::unique_ptr<std::uint16_t[]> lod_levels_;
  int width_ = 0;
  int height_ = 0;
  float clear_depth_ = 0.0f;
  int dirty_x0_ = 0, dirty_y0_ = 0, dirty_x1_ = -1, dirty_y1_ = -1;
  bool cleared_all_ = false;
};

}  // namespace arkin::render
