// Distances between a line segment (the axis of a capsule) and the solid primitives a scene declares:
// an axis-aligned box centred at the origin and a cylinder about z centred at the origin. Everything is
// in the primitive's own frame, metres. Distances are >= 0 and 0 when the segment touches or enters the
// solid. No allocation, no exceptions, a fixed amount of work per call.
//
// Accuracy: the box distance is exact up to rounding (the squared distance along the segment is
// piecewise quadratic, minimised on each piece). The cylinder distance minimises a convex function of
// the segment parameter by golden-section search with kCylinderIterations steps and returns a
// conservative value: never above the true distance, below it by at most
// 2 * kCylinderIterationShrink^kCylinderIterations * |b - a| (1.1e-6 m for a 1 m segment).
#pragma once

#include <Eigen/Core>

namespace arkin::kinematics {

inline constexpr int kCylinderIterations = 30;
inline constexpr double kCylinderIterationShrink = 0.6180339887498949;  // golden-section interval ratio

// Point p to the solid box [-h, h] (h: half extents, all >= 0).
double point_box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& half_extents) noexcept;
// Segment [a, b] to the solid box [-h, h]. a == b is a point.
double segment_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& half_extents) noexcept;

// Point p to the solid cylinder x^2 + y^2 <= radius^2, |z| <= half_height.
double point_cylinder_distance(const Eigen::Vector3d& p, double radius, double half_height) noexcept;
// Segment [a, b] to the same solid cylinder, conservatively (see above). a == b is a point (exact).
double segment_cylinder_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                                 double half_height) noexcept;

// Point p to the segment [a, b] (a == b: a point).
double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept;

}  // namespace arkin::kinematics
