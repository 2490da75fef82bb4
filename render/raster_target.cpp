#include "render/raster_target.hpp"

#include <algorithm>
#include <climits>

namespace arkin::render {

RasterTarget::RasterTarget(int max_width, int max_height, std::size_t max_vertices)
    : max_width_(std::max(max_width, 1)),
      max_height_(std::max(max_height, 1)),
      max_vertices_(max_vertices),
      depth_(std::make_unique<float[]>(static_cast<std::size_t>(max_width_) * static_cast<std::size_t>(max_height_) +
                                       kDepthPadding)),
      vertices_(std::make_unique<ScreenVertex[]>(max_vertices == 0 ? 1 : max_vertices)),
      plans_(std::make_unique_for_overwrite<InstancePlan[]>(limits::kMaxInstances)),
      order_(std::make_unique_for_overwrite<std::uint32_t[]>(limits::kMaxInstances)),
      vertex_owner_(std::make_unique_for_overwrite<std::uint32_t[]>(limits::kMaxMeshes)),
      lod_levels_(std::make_unique_for_overwrite<std::uint16_t[]>(limits::kMaxLods)) {}

Status RasterTarget::begin_frame(int width, int height, float far_m) noexcept {
  if (width <= 0 || height <= 0 || width > max_width_ || height > max_height_) {
    return {StatusCode::kCapacityExceeded, "render: frame larger than the raster target"};
  }
  if (!(far_m > 0.0f)) {
    return {StatusCode::kInvalidArgument, "render: far plane must be positive"};
  }
  const float clear = 1.0f / far_m;
  if (width != width_ || height != height_ || clear != clear_depth_ || !cleared_all_) {
    width_ = width;
    height_ = height;
    clear_depth_ = clear;
    std::fill(depth_.get(), depth_.get() + static_cast<std::ptrdiff_t>(width) * height, clear);
    cleared_all_ = true;
  } else if (dirty_x1_ >= dirty_x0_ && dirty_y1_ >= dirty_y0_) {
    const int x0 = std::max(dirty_x0_, 0), x1 = std::min(dirty_x1_, width_ - 1);
    const int y0 = std::max(dirty_y0_, 0), y1 = std::min(dirty_y1_, height_ - 1);
    for (int y = y0; y <= y1; ++y) {
      std::fill(depth_row(y) + x0, depth_row(y) + x1 + 1, clear);
    }
  }
  dirty_x0_ = INT_MAX;
  dirty_y0_ = INT_MAX;
  dirty_x1_ = INT_MIN;
  dirty_y1_ = INT_MIN;
  return Status::ok();
}

}  // namespace arkin::render
