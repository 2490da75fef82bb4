// Splits one planar polygon (any vertex count, convex or not, no holes) into triangles that keep its
// winding: ear clipping in the polygon's own plane. Start-up only (allocates).
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

namespace arkin::render {

// Polygons larger than this are fanned instead of ear-clipped (ear clipping is quadratic and more).
inline constexpr std::size_t kMaxEarClipVertices = 256;

// Appends triangles as index triples into `corners` (0 .. corners.size()-1), same winding as the polygon.
// Degenerate or self-intersecting remainders fall back to a fan, so every input yields n-2 triangles.
void triangulate_polygon(std::span<const Eigen::Vector3f> corners, std::vector<std::array<int, 3>>& out);

}  // namespace arkin::render
