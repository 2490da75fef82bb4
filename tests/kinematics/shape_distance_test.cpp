// Segment-to-solid distances: exact cases (touching, inside, parallel to a face, degenerate segments)
// and agreement with brute-force sampling on deterministic random segments.
#include "kinematics/shape_distance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/kinematics/random_configurations.hpp"

namespace arkin::kinematics {
namespace {

using Eigen::Vector3d;
using testing::Random;

const Vector3d kHalf(0.5, 0.25, 0.125);  // box half extents, exact in binary

TEST(ShapeDistance, PointBoxInsideFaceEdgeCorner) {
  EXPECT_EQ(point_box_distance({0.1, -0.1, 0.0}, kHalf), 0.0);
  EXPECT_EQ(point_box_distance({0.5, 0.25, 0.125}, kHalf), 0.0);  // on the corner
  EXPECT_DOUBLE_EQ(point_box_distance({0.75, 0.0, 0.0}, kHalf), 0.25);
  EXPECT_DOUBLE_EQ(point_box_distance({0.75, 0.5, 0.0}, kHalf), std::hypot(0.25, 0.25));
  EXPECT_DOUBLE_EQ(point_box_distance({-1.5, -1.25, -1.125}, kHalf), std::sqrt(3.0));
}

TEST(ShapeDistance, SegmentBoxParallelToAFace) {
  // Above the top face, longer than the box: the distance is the height above the face.
  EXPECT_DOUBLE_EQ(segment_box_distance({-2.0, 0.0, 0.625}, {2.0, 0.1, 0.625}, kHalf), 0.5);
  // Beside the +x face, along y.
  EXPECT_DOUBLE_EQ(segment_box_distance({0.75, -3.0, 0.0}, {0.75, 3.0, 0.0}, kHalf), 0.25);
}

TEST(ShapeDistance, SegmentBoxTouchingCrossingInside) {
  EXPECT_EQ(segment_box_distance({-2.0, 0.0, 0.125}, {2.0, 0.0, 0.125}, kHalf), 0.0);  // lies on the face
  EXPECT_EQ(segment_box_distance({0.0, 0.0, 0.125}, {0.0, 0.0, 2.0}, kHalf), 0.0);     // starts on the face
  EXPECT_EQ(segment_box_distance({-3.0, -1.0, 0.0}, {3.0, 1.0, 0.0}, kHalf), 0.0);     // passes through
  EXPECT_EQ(segment_box_distance({-0.1, 0.0, 0.0}, {0.1, 0.1, 0.1}, kHalf), 0.0);      // wholly inside
}

TEST(ShapeDistance, SegmentBoxPassingAnEdgeDiagonally) {
  // Crosses the line x = 0.5 + s, y = 0.25 + s (outside the +x+y edge) at 45 degrees in the z = 0 plane:
  // the closest point to the edge is the segment's midpoint, at distance s * sqrt(2).
  const double s = 0.25;
  const Vector3d a(0.5 + 2 * s, 0.25, 0.0), b(0.5, 0.25 + 2 * s, 0.0);
  EXPECT_NEAR(segment_box_distance(a, b, kHalf), s * std::sqrt(2.0), 1e-15);
}

TEST(ShapeDistance, ZeroLengthSegmentIsAPoint) {
  const Vector3d p(0.9, -0.6, 0.3);
  EXPECT_DOUBLE_EQ(segment_box_distance(p, p, kHalf), point_box_distance(p, kHalf));
  EXPECT_DOUBLE_EQ(segment_cylinder_distance(p, p, 0.25, 0.125), point_cylinder_distance(p, 0.25, 0.125));
  EXPECT_DOUBLE_EQ(point_segment_distance({1.0, 1.0, 1.0}, p, p), (Vector3d(1.0, 1.0, 1.0) - p).norm());
}

TEST(ShapeDistance, PointCylinderSideCapRim) {
  EXPECT_EQ(point_cylinder_distance({0.1, 0.1, 0.1}, 0.25, 0.125), 0.0);
  EXPECT_DOUBLE_EQ(point_cylinder_distance({0.0, 0.75, 0.0}, 0.25, 0.125), 0.5);                      // side
  EXPECT_DOUBLE_EQ(point_cylinder_distance({0.1, 0.0, -0.625}, 0.25, 0.125), 0.5);                    // below the cap
  EXPECT_DOUBLE_EQ(point_cylinder_distance({0.5, 0.0, 0.375}, 0.25, 0.125), std::hypot(0.25, 0.25));  // rim
}

// The cylinder distance is conservative: at most kCylinderBound * |b - a| below the true value, never above.
const double kCylinderBound = 2.0 * std::pow(kCylinderIterationShrink, kCylinderIterations);

TEST(ShapeDistance, SegmentCylinderCases) {
  // Parallel to the axis beside it, longer than the cylinder (length 4).
  const double beside = segment_cylinder_distance({0.0, 0.75, -2.0}, {0.0, 0.75, 2.0}, 0.25, 0.125);
  EXPECT_LE(beside, 0.5);
  EXPECT_GE(beside, 0.5 - 4.0 * kCylinderBound);
  // Across the top, above the cap.
  const double above = segment_cylinder_distance({-2.0, 0.1, 0.375}, {2.0, 0.1, 0.375}, 0.25, 0.125);
  EXPECT_LE(above, 0.25);
  EXPECT_GE(above, 0.25 - 4.0 * kCylinderBound);
  // Touching the side, through the middle, inside: contact.
  EXPECT_EQ(segment_cylinder_distance({0.25, -1.0, 0.0}, {0.25, 1.0, 0.0}, 0.25, 0.125), 0.0);
  EXPECT_EQ(segment_cylinder_distance({-1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, 0.25, 0.125), 0.0);
  EXPECT_EQ(segment_cylinder_distance({0.0, 0.0, -0.1}, {0.1, 0.0, 0.1}, 0.25, 0.125), 0.0);
  // Skew past the rim: the closest approach is to the circle edge.
  const double rim = segment_cylinder_distance({1.0, -1.0, 0.5}, {1.0, 1.0, 0.5}, 0.25, 0.125);
  EXPECT_LE(rim, std::hypot(0.75, 0.375));
  EXPECT_GE(rim, std::hypot(0.75, 0.375) - 2.0 * kCylinderBound);
}

// Brute force: the minimum over densely sampled points of the segment, each with the point distance.
// The exact value is never above it and below it by at most the sample spacing (distance is 1-Lipschitz).
template <typename PointDistance>
double sampled_segment_distance(const Vector3d& a, const Vector3d& b, PointDistance point_distance) {
  constexpr int kSamples = 4000;
  double best = INFINITY;
  for (int i = 0; i <= kSamples; ++i) {
    best = std::min(best, point_distance(a + (b - a) * (static_cast<double>(i) / kSamples)));
  }
  return best;
}

TEST(ShapeDistance, SegmentDistancesAgreeWithSampling) {
  Random random(7);
  int touching = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Vector3d a(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
    const Vector3d b(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
    const Vector3d half(random.uniform(0.05, 0.5), random.uniform(0.05, 0.5), random.uniform(0.05, 0.5));
    const double radius = random.uniform(0.05, 0.5), half_height = random.uniform(0.05, 0.5);
    const double spacing = (b - a).norm() / 4000.0;

    const double box = segment_box_distance(a, b, half);
    const double box_sampled =
        sampled_segment_distance(a, b, [&](const Vector3d& p) { return point_box_distance(p, half); });
    EXPECT_LE(box, box_sampled + 1e-12) << trial;
    EXPECT_GE(box, box_sampled - spacing - 1e-12) << trial;

    const double cyl = segment_cylinder_distance(a, b, radius, half_height);
    const double cyl_sampled = sampled_segment_distance(
        a, b, [&](const Vector3d& p) { return point_cylinder_distance(p, radius, half_height); });
    EXPECT_LE(cyl, cyl_sampled + 1e-14) << trial;  // conservative: never above the true distance
    EXPECT_GE(cyl, cyl_sampled - spacing - kCylinderBound * (b - a).norm() - 1e-12) << trial;
    touching += box == 0.0;
  }
  // Both regimes exercised: segments that enter the box and segments that miss it.
  EXPECT_GT(touching, 20);
  EXPECT_LT(touching, 380);
}

// Point distances against the surface of the solid sampled on a grid (for points outside).
TEST(ShapeDistance, PointDistancesAgreeWithSurfaceSampling) {
  Random random(11);
  constexpr int kGrid = 60;
  for (int trial = 0; trial < 40; ++trial) {
    Vector3d p(random.uniform(-1.5, 1.5), random.uniform(-1.5, 1.5), random.uniform(-1.5, 1.5));
    if (point_box_distance(p, kHalf) == 0.0) p.x() += 2.0;
    double sampled = INFINITY;
    for (int face = 0; face < 6; ++face) {
      const int axis = face / 2;
      for (int i = 0; i <= kGrid; ++i) {
        for (int j = 0; j <= kGrid; ++j) {
          Vector3d s;
          s[axis] = face % 2 ? kHalf[axis] : -kHalf[axis];
          s[(axis + 1) % 3] = kHalf[(axis + 1) % 3] * (2.0 * i / kGrid - 1.0);
          s[(axis + 2) % 3] = kHalf[(axis + 2) % 3] * (2.0 * j / kGrid - 1.0);
          sampled = std::min(sampled, (p - s).norm());
        }
      }
    }
    const double exact = point_box_distance(p, kHalf);
    EXPECT_LE(exact, sampled + 1e-12);
    EXPECT_GE(exact, sampled - 2.0 * kHalf.x() / kGrid);

    const double radius = 0.25, half_height = 0.125;
    Vector3d q = p;
    if (point_cylinder_distance(q, radius, half_height) == 0.0) q.z() += 1.0;
    double cyl_sampled = INFINITY;
    for (int i = 0; i <= kGrid; ++i) {
      const double angle = 2.0 * M_PI * i / kGrid;
      for (int j = 0; j <= kGrid; ++j) {
        const double f = static_cast<double>(j) / kGrid;
        const Vector3d side(radius * std::cos(angle), radius * std::sin(angle), half_height * (2.0 * f - 1.0));
        const Vector3d top(radius * f * std::cos(angle), radius * f * std::sin(angle), half_height);
        const Vector3d bottom(top.x(), top.y(), -half_height);
        cyl_sampled = std::min({cyl_sampled, (q - side).norm(), (q - top).norm(), (q - bottom).norm()});
      }
    }
    const double cyl = point_cylinder_distance(q, radius, half_height);
    EXPECT_LE(cyl, cyl_sampled + 1e-12);
    EXPECT_GE(cyl, cyl_sampled - 2.0 * M_PI * radius / kGrid);
  }
}

}  // namespace
}  // namespace arkin::kinematics
