#include "render/rasterizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "base/heap_guard.hpp"
#include "render/overlays.hpp"
#include "render/scene_extent.hpp"
#include "render/vrml_loader.hpp"
#include "tests/render/render_test_scenes.hpp"

namespace {

using namespace arkin::render;
using arkin::Pose3;
using arkin::Rgb8;
using test::Frame;

constexpr float kWhite[3] = {1, 1, 1};
constexpr float kBlack[3] = {0, 0, 0};

// Pixels written by one triangle into a fresh target and black frame.
std::vector<int> coverage(const RasterVertex& a, const RasterVertex& b, const RasterVertex& c, int w = 64, int h = 64) {
  RasterTarget target(w, h, 16);
  EXPECT_TRUE(target.begin_frame(w, h, 100.0f).is_ok());
  Frame frame(w, h);
  rasterize_triangle(a, b, c, RasterMode::kOpaque, 1.0f, target, frame.view());
  std::vector<int> covered;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (frame.at(x, y).r != 0) {
        covered.push_back(y * w + x);
      }
    }
  }
  return covered;
}

RasterVertex rv(float x, float y) {
  return {x, y, 1.0f, {255, 255, 255}};
}

TEST(TopLeftRule, SquareOnPixelCentresFillsLeftAndTopEdgesOnly) {
  // Square with corners on pixel centres (10,10)-(20,20), split along the diagonal.
  const auto t1 = coverage(rv(10, 10), rv(20, 10), rv(20, 20));
  const auto t2 = coverage(rv(10, 10), rv(20, 20), rv(10, 20));
  std::vector<int> all(t1);
  all.insert(all.end(), t2.begin(), t2.end());
  std::sort(all.begin(), all.end());
  EXPECT_EQ(std::adjacent_find(all.begin(), all.end()), all.end()) << "a pixel on the diagonal was filled twice";
  ASSERT_EQ(all.size(), 100u);
  for (int y = 10; y < 20; ++y) {
    for (int x = 10; x < 20; ++x) {
      EXPECT_TRUE(std::binary_search(all.begin(), all.end(), y * 64 + x)) << x << "," << y;
    }
  }
}

TEST(TopLeftRule, EitherWindingGivesTheSamePixels) {
  EXPECT_EQ(coverage(rv(3.3f, 4.1f), rv(40.7f, 9.9f), rv(12.2f, 50.5f)),
            coverage(rv(3.3f, 4.1f), rv(12.2f, 50.5f), rv(40.7f, 9.9f)));
}

TEST(TopLeftRule, FanAroundAPixelCentreCoversItExactlyOnce) {
  // Eight triangles meeting at the pixel centre (30, 30): that pixel must belong to exactly one.
  const float cx = 30, cy = 30;
  int owners = 0;
  std::size_t total = 0;
  for (int i = 0; i < 8; ++i) {
    const float a0 = static_cast<float>(i) * 0.785398f, a1 = static_cast<float>(i + 1) * 0.785398f;
    const auto cov = coverage(rv(cx, cy), rv(cx + 20 * std::cos(a0), cy + 20 * std::sin(a0)),
                              rv(cx + 20 * std::cos(a1), cy + 20 * std::sin(a1)));
    owners += std::binary_search(cov.begin(), cov.end(), 30 * 64 + 30) ? 1 : 0;
    total += cov.size();
  }
  EXPECT_EQ(owners, 1);
  // The octagon's area is 8 * 0.5 * 400 * sin(45 deg) = 1131 px; the pixel count tracks it.
  EXPECT_NEAR(static_cast<double>(total), 1131.4, 40.0);
}

TEST(TopLeftRule, SubPixelShiftsMoveEdgesAtEighthBitResolution) {
  // A left edge at x = 10 includes column 10; shifted right by 1/256 px it no longer does.
  const auto on = coverage(rv(10, 5), rv(10, 30), rv(30, 5));
  const auto off = coverage(rv(10 + 1.0f / 256, 5), rv(10 + 1.0f / 256, 30), rv(30, 5));
  EXPECT_TRUE(std::binary_search(on.begin(), on.end(), 10 * 64 + 10));
  EXPECT_FALSE(std::binary_search(off.begin(), off.end(), 10 * 64 + 10));
  // Below 1/512 px the shift is snapped away: same pixels.
  EXPECT_EQ(on, coverage(rv(10 + 1.0f / 1024, 5), rv(10 + 1.0f / 1024, 30), rv(30, 5)));
}

// Row y of a 16 x 16 target gets a span of y + 1 pixels (x = 0..y), drawn as a thin quad whose edges lie between
// pixel centres, with colour 8 x + 4 or, with `out_of_range`, a ramp from -100 to 400 that needs the clamp. In rows
// 1, 5, 9 and 13 every third pixel holds a nearer depth beforehand. Spans of every length, whole groups of four
// ending where the span ends (rows 3, 7, 11, 15), groups cut by the span's end, the last row's end (its group
// reads past the row), and lanes whose depth test fails: only the span's passing pixels change.
void expect_only_span_pixels_change(RasterMode mode, bool out_of_range) {
  constexpr int kSize = 16;
  constexpr Rgb8 kUntouched{7, 7, 7};
  RasterTarget target(kSize, kSize, 16);
  ASSERT_TRUE(target.begin_frame(kSize, kSize, 100.0f).is_ok());
  const float clear = target.clear_depth();
  auto nearer_before = [](int x, int y) { return y % 4 == 1 && x % 3 == 0; };
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      if (nearer_before(x, y)) {
        target.depth_row(y)[x] = 10.0f;
      }
    }
  }
  Frame frame(kSize, kSize, kUntouched);
  const float low = out_of_range ? -100.0f : 0.0f;
  std::uint64_t expected_writes = 0, writes = 0;
  for (int y = 0; y < kSize; ++y) {
    const float length = static_cast<float>(y + 1);
    const float high = out_of_range ? 400.0f : 8.0f * length;
    auto vertex = [&](float x, float dy, float value) {
      return RasterVertex{x, static_cast<float>(y) + dy, 1.0f, {value, value, value}};
    };
    const RasterVertex a = vertex(-0.5f, -0.5f, low), b = vertex(length - 0.5f, -0.5f, high),
                       c = vertex(length - 0.5f, 0.5f, high), d = vertex(-0.5f, 0.5f, low);
    writes += rasterize_triangle(a, b, c, mode, 1.0f, target, frame.view());
    writes += rasterize_triangle(a, c, d, mode, 1.0f, target, frame.view());
    for (int x = 0; x < kSize; ++x) {
      const bool in_span = x <= y;
      const bool passes = in_span && !nearer_before(x, y);
      const float depth = target.depth_row(y)[x];
      EXPECT_EQ(depth, passes ? 1.0f : (nearer_before(x, y) ? 10.0f : clear)) << x << "," << y;
      const Rgb8 p = frame.at(x, y);
      if (!passes || mode == RasterMode::kDepthOnly) {
        EXPECT_TRUE(p.r == kUntouched.r && p.g == kUntouched.g && p.b == kUntouched.b) << x << "," << y;
        continue;
      }
      ++expected_writes;
      const double ramp = low + (high - low) * (x + 0.5) / length;
      const int level = static_cast<int>(std::lround(std::clamp(ramp, 0.0, 255.0)));
      EXPECT_NEAR(p.r, level, out_of_range ? 1 : 0) << x << "," << y;
      EXPECT_TRUE(p.g == p.r && p.b == p.r) << x << "," << y;
    }
  }
  EXPECT_EQ(writes, expected_writes);
}

TEST(Rasterizer, OpaqueSpansWriteExactlyTheirPassingPixels) {
  expect_only_span_pixels_change(RasterMode::kOpaque, false);
}

TEST(Rasterizer, ClampedSpansWriteExactlyTheirPassingPixels) {
  expect_only_span_pixels_change(RasterMode::kOpaque, true);
}

TEST(Rasterizer, DepthOnlySpansWriteDepthAndNoColour) {
  expect_only_span_pixels_change(RasterMode::kDepthOnly, false);
}

// Slivers a few 1/256 px high and hundreds of pixels long (the worst-conditioned colour planes), with vertex colours
// at the ends of the range: every pixel written stays within 2 levels of the exact (double) interpolation, never
// wrapped past 0 or 255.
TEST(Rasterizer, SliverTrianglesNeverWrapTheirColours) {
  constexpr int kSize = 64;
  std::uint32_t seed = 12345;
  auto uniform = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<double>(seed >> 8) / static_cast<double>(1u << 24);
  };
  int checked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    RasterTarget target(kSize, kSize, 16);
    ASSERT_TRUE(target.begin_frame(kSize, kSize, 100.0f).is_ok());
    Frame frame(kSize, kSize, {7, 7, 7});
    // A long edge across the frame and a third vertex a hair off it, near a row of pixel centres.
    // The ends lie far outside the frame, the triangle is a few 1/256 px high across a row of pixel centres.
    const double y = 5 + std::floor(uniform() * 50), x0 = -400 + uniform() * 300, x1 = 100 + uniform() * 300;
    const double xm = x0 + (x1 - x0) * uniform(), sub = 1.0 / 256;
    RasterVertex v[3];
    const double px[3] = {x0, x1, xm},
                 py[3] = {y - sub * std::floor(1 + uniform() * 3), y - sub * std::floor(1 + uniform() * 3),
                          y + sub * std::floor(1 + uniform() * 3)};
    double colour[3];
    for (int i = 0; i < 3; ++i) {
      colour[i] = uniform() < 0.5 ? 0.0 : 255.0;
      v[i] = {static_cast<float>(px[i]),
              static_cast<float>(py[i]),
              1.0f,
              {static_cast<float>(colour[i]), static_cast<float>(colour[i]), static_cast<float>(colour[i])}};
    }
    rasterize_triangle(v[0], v[1], v[2], RasterMode::kOpaque, 1.0f, target, frame.view());
    // The exact interpolation over the snapped vertices (1/256 px).
    double sx[3], sy[3];
    for (int i = 0; i < 3; ++i) {
      sx[i] = std::round(static_cast<double>(v[i].px) * 256) / 256;
      sy[i] = std::round(static_cast<double>(v[i].py) * 256) / 256;
    }
    const double d = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
    for (int yy = 0; yy < kSize; ++yy) {
      for (int xx = 0; xx < kSize; ++xx) {
        const Rgb8 p = frame.at(xx, yy);
        if (p.r == 7 && p.g == 7 && p.b == 7) continue;
        const double l1 = ((xx - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (yy - sy[0])) / d;
        const double l2 = ((sx[1] - sx[0]) * (yy - sy[0]) - (xx - sx[0]) * (sy[1] - sy[0])) / d;
        const double exact = colour[0] + l1 * (colour[1] - colour[0]) + l2 * (colour[2] - colour[0]);
        EXPECT_NEAR(p.r, exact, 2.0) << "trial " << trial << " pixel " << xx << "," << yy;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(Rasterizer, TessellatedAlphaGridHasNoCracksAndNoDoubleBlends) {
  MeshSetBuilder builder;
  // A 0.8 m x 0.6 m plane 2 m in front, 40 x 30 jittered cells: ~2400 triangles, edges at arbitrary
  // sub-pixel positions. Emissive white, no diffuse: every covered pixel gets exactly the same colour.
  test::add_grid(builder, {-0.4f, -0.3f, 2.0f}, {0.4f, -0.3f, 2.0f}, {-0.4f, 0.3f, 2.0f}, 40, 30, 0.6f, kBlack, kWhite,
                 false);
  const MeshSet set = builder.build();
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480);
  const Pose3 pose = Pose3::identity();
  for (bool frontmost : {false, true}) {
    Frame frame(640, 480);
    ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
    DrawOptions options;
    options.alpha = 0.5f;
    options.translucent = frontmost ? TranslucentOrder::kFrontmostOnly : TranslucentOrder::kEveryLayer;
    RenderStats stats;
    ASSERT_TRUE(draw_meshes(set, {&pose, 1}, camera, options, target, frame.view(), &stats).is_ok());
    EXPECT_EQ(stats.triangles_drawn, 2400u);
    // Projected plane spans x 319.5 +- 120, y 239.5 +- 90. Every pixel strictly inside: exactly one blend
    // of white over black at 0.5 -> 128 (a crack leaves 0, a double blend gives 191).
    int cracks = 0, doubles = 0;
    for (int y = 151; y <= 328; ++y) {
      for (int x = 201; x <= 438; ++x) {
        const int v = frame.at(x, y).r;
        cracks += v == 0;
        doubles += v > 130;
        EXPECT_EQ(v, 128) << x << "," << y;
        if (v != 128) {
          break;
        }
      }
    }
    EXPECT_EQ(cracks, 0);
    EXPECT_EQ(doubles, 0);
    EXPECT_EQ(stats.pixels_written, 240u * 180u) << "each pixel centre of the plane written exactly once";
  }
}

TEST(Rasterizer, NearPlaneCrossingFloorMatchesTheAnalyticFootprint) {
  // A floor 0.5 m below the camera (y down), x in [-1, 1], z from -1 (behind the camera) to 5.
  MeshSetBuilder builder;
  test::add_grid(builder, {-1, 0.5f, -1}, {-1, 0.5f, 5}, {1, 0.5f, -1}, 4, 6, 0.0f, kBlack, kWhite, false);
  const MeshSet set = builder.build();
  const RenderCamera camera = test::vga_camera(0.1, 50.0);
  RasterTarget target(640, 480);
  Frame frame(640, 480);
  ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
  const Pose3 pose = Pose3::identity();
  RenderStats stats;
  ASSERT_TRUE(draw_meshes(set, {&pose, 1}, camera, DrawOptions{}, target, frame.view(), &stats).is_ok());
  EXPECT_GT(stats.triangles_clipped, 0u);
  int checked = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; u += 3) {
      const bool filled = frame.at(u, v).r != 0;
      const double dy = (v - 239.5) / 600.0;
      if (dy <= 0.0) {
        EXPECT_FALSE(filled) << "above the horizon " << u << "," << v;
        continue;
      }
      const double z = 0.5 / dy, x = (u - 319.5) / 600.0 * z;
      const bool inside = z > 0.1 * 1.02 && z < 5.0 * 0.98 && std::abs(x) < 0.98;
      const bool outside = z > 5.0 * 1.02 || std::abs(x) > 1.02;
      if (inside) {
        EXPECT_TRUE(filled) << u << "," << v;
        ++checked;
      } else if (outside) {
        EXPECT_FALSE(filled) << u << "," << v;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 50000);
}

TEST(Rasterizer, InterpenetratingPlanesShowTheNearerSurfaceEitherOrder) {
  // Red plane z = 2 + 0.5 x and green plane z = 2 - 0.5 x cross at x = 0: left half red, right half green.
  const float red[3] = {1, 0, 0}, green[3] = {0, 1, 0};
  for (int order = 0; order < 2; ++order) {
    MeshSetBuilder builder;
    const Eigen::Vector3f r00(-0.5f, -0.4f, 1.75f), r10(0.5f, -0.4f, 2.25f), r01(-0.5f, 0.4f, 1.75f);
    const Eigen::Vector3f g00(-0.5f, -0.4f, 2.25f), g10(0.5f, -0.4f, 1.75f), g01(-0.5f, 0.4f, 2.25f);
    if (order == 0) {
      test::add_grid(builder, r00, r10, r01, 7, 5, 0.3f, kBlack, red, false);
      test::add_grid(builder, g00, g10, g01, 7, 5, 0.3f, kBlack, green, false);
    } else {
      test::add_grid(builder, g00, g10, g01, 7, 5, 0.3f, kBlack, green, false);
      test::add_grid(builder, r00, r10, r01, 7, 5, 0.3f, kBlack, red, false);
    }
    const MeshSet set = builder.build();
    const RenderCamera camera = test::vga_camera();
    RasterTarget target(640, 480);
    Frame frame(640, 480);
    ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
    const Pose3 pose = Pose3::identity();
    ASSERT_TRUE(draw_meshes(set, {&pose, 1}, camera, DrawOptions{}, target, frame.view()).is_ok());
    int wrong = 0;
    for (int y = 200; y < 280; ++y) {
      for (int x = 200; x < 440; ++x) {
        if (std::abs(x - 319.5) < 2) {
          continue;  // the intersection line itself
        }
        const Rgb8 p = frame.at(x, y);
        wrong += x < 319.5 ? !(p.r == 255 && p.g == 0) : !(p.g == 255 && p.r == 0);
      }
    }
    EXPECT_EQ(wrong, 0) << "order " << order;
  }
}

MeshSet load_box(float size) {
  MeshSetBuilder builder;
  const std::string text =
      "#VRML V2.0 utf8\nShape { appearance Appearance { material Material { diffuseColor 1 1 1 } }"
      " geometry Box { size " +
      std::to_string(size) + " " + std::to_string(size) + " " + std::to_string(size) + " } }";
  const LoadReport r = load_vrml_string(text, "box.wrl", "", builder);
  EXPECT_TRUE(r.ok) << r.error;
  return builder.build();
}

TEST(Rasterizer, BackFacesOfSolidMeshesAreCulled) {
  const MeshSet box = load_box(0.4f);
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480);
  const Pose3 outside = Pose3::from_axis_angle({1, 1, 0}, 0.6, {0, 0, 2});
  Frame frame(640, 480);
  ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
  RenderStats stats;
  ASSERT_TRUE(draw_meshes(box, {&outside, 1}, camera, DrawOptions{}, target, frame.view(), &stats).is_ok());
  EXPECT_EQ(stats.triangles_in, 12u);
  EXPECT_EQ(stats.triangles_culled, 6u);  // a convex solid shows at most half its faces
  // From inside a solid box nothing is front-facing.
  const Pose3 inside = Pose3::identity();
  Frame frame2(640, 480);
  ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
  RenderStats stats2;
  ASSERT_TRUE(draw_meshes(box, {&inside, 1}, camera, DrawOptions{}, target, frame2.view(), &stats2).is_ok());
  EXPECT_EQ(stats2.pixels_written, 0u);
}

TEST(Rasterizer, FrontmostGhostBlendsOncePerPixelAllLayersOtherwise) {
  const MeshSet box = load_box(0.4f);
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480);
  const Pose3 pose = Pose3::from_axis_angle({1, 1, 0}, 0.6, {0, 0, 2});
  DrawOptions options;
  options.alpha = 0.5f;
  options.cull_back_faces = false;  // back faces overlap the front ones: two layers per pixel
  std::uint64_t written[2];
  for (int frontmost = 0; frontmost < 2; ++frontmost) {
    options.translucent = frontmost == 1 ? TranslucentOrder::kFrontmostOnly : TranslucentOrder::kEveryLayer;
    Frame frame(640, 480);
    ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
    RenderStats stats;
    ASSERT_TRUE(draw_meshes(box, {&pose, 1}, camera, options, target, frame.view(), &stats).is_ok());
    written[frontmost] = stats.pixels_written;
  }
  EXPECT_GT(written[1], 1000u);
  // Without the pre-pass, back faces behind front faces blend too: about twice the writes.
  EXPECT_NEAR(static_cast<double>(written[0]) / static_cast<double>(written[1]), 2.0, 0.05);
}

// Two solid boxes, the far one listed first, overlapping on screen: nearest-first blending gives the picture of
// the depth pre-pass (each pixel blends once, with the nearer box) in one pass; every-layer blending does not.
TEST(Rasterizer, NearestFirstGhostMatchesTheDepthPrepassForSeparateConvexMeshes) {
  MeshSetBuilder builder;
  const std::string box =
      "#VRML V2.0 utf8\nShape { appearance Appearance { material Material { diffuseColor 1 1 1 } }"
      " geometry Box { size 0.4 0.4 0.4 } }";
  ASSERT_TRUE(load_vrml_string(box, "far.wrl", "", builder, 0).ok);
  ASSERT_TRUE(load_vrml_string(box, "near.wrl", "", builder, 1).ok);
  const MeshSet set = builder.build();
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480);
  const Pose3 poses[2] = {Pose3::from_axis_angle({1, 1, 0}, 0.5, {0.1, 0.05, 2.6}),
                          Pose3::from_axis_angle({0, 1, 1}, 0.4, {-0.05, 0, 2.0})};
  std::vector<Rgb8> pictures[3];
  std::uint64_t written[3];
  const TranslucentOrder orders[3] = {TranslucentOrder::kFrontmostOnly, TranslucentOrder::kNearestFirst,
                                      TranslucentOrder::kEveryLayer};
  for (int i = 0; i < 3; ++i) {
    Frame frame(640, 480);
    ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
    DrawOptions options;
    options.alpha = 0.5f;
    options.translucent = orders[i];
    RenderStats stats;
    ASSERT_TRUE(draw_meshes(set, {poses, 2}, camera, options, target, frame.view(), &stats).is_ok());
    pictures[i] = frame.pixels;
    written[i] = stats.pixels_written;
  }
  EXPECT_GT(written[0], 5000u);
  EXPECT_EQ(written[1], written[0]);
  EXPECT_TRUE(pictures[1] == pictures[0]) << "nearest-first differs from the depth pre-pass";
  EXPECT_GT(written[2], written[0] + 500) << "the boxes should overlap on screen";
}

TEST(Rasterizer, DirtyRectangleClearLeavesNoStaleDepth) {
  const MeshSet box = load_box(0.3f);
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480);
  const Pose3 near_pose = Pose3::translation({0.1, 0, 0.8});
  const Pose3 far_pose = Pose3::from_axis_angle({0, 1, 0}, 0.4, {0.05, 0.02, 3.0});
  Frame first(640, 480), second(640, 480), fresh(640, 480);
  ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
  ASSERT_TRUE(draw_meshes(box, {&near_pose, 1}, camera, DrawOptions{}, target, first.view()).is_ok());
  ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
  ASSERT_TRUE(draw_meshes(box, {&far_pose, 1}, camera, DrawOptions{}, target, second.view()).is_ok());
  RasterTarget other(640, 480);
  ASSERT_TRUE(other.begin_frame(640, 480, camera.far_m).is_ok());
  ASSERT_TRUE(draw_meshes(box, {&far_pose, 1}, camera, DrawOptions{}, other, fresh.view()).is_ok());
  EXPECT_EQ(second.pixels, fresh.pixels);
  int lit = 0;
  for (const Rgb8& p : second.pixels) {
    lit += p.r != 0;
  }
  EXPECT_GT(lit, 1000);
}

TEST(Rasterizer, WireframeAndShadingModesDrawDifferently) {
  const MeshSet box = load_box(0.4f);
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480);
  const Pose3 pose = Pose3::from_axis_angle({1, 1, 0}, 0.6, {0, 0, 2});
  auto count = [&](const DrawOptions& options, std::vector<Rgb8>* out) {
    Frame frame(640, 480);
    EXPECT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
    EXPECT_TRUE(draw_meshes(box, {&pose, 1}, camera, options, target, frame.view()).is_ok());
    int n = 0;
    for (const Rgb8& p : frame.pixels) {
      n += p != Rgb8{0, 0, 0};
    }
    if (out != nullptr) {
      *out = frame.pixels;
    }
    return n;
  };
  DrawOptions fill, wire, flat;
  wire.wireframe = true;
  flat.shading = Shading::kFlat;
  std::vector<Rgb8> gouraud_pixels, flat_pixels;
  const int filled = count(fill, &gouraud_pixels);
  const int lines = count(wire, nullptr);
  EXPECT_EQ(count(flat, &flat_pixels), filled);  // same footprint
  EXPECT_GT(lines, 200);
  EXPECT_LT(lines, filled / 3);
  // Flat: every face has one colour. Box vertex normals are per face too, so Gouraud equals flat here up
  // to rounding of the interpolated colour.
  int differ = 0;
  for (std::size_t i = 0; i < flat_pixels.size(); ++i) {
    differ += std::abs(flat_pixels[i].r - gouraud_pixels[i].r) > 1;
  }
  EXPECT_EQ(differ, 0);
}

TEST(Rasterizer, ProjectionMatchesTheSharedCameraModel) {
  arkin::CameraIntrinsics intrinsics;
  intrinsics.distortion = {-0.28, 0.07, 0.001, -0.0005, 0.01};
  const RenderCamera camera = make_render_camera(intrinsics, 0.05, 20).value();
  double worst = 0;
  for (double x = -0.4; x <= 0.4; x += 0.05) {
    for (double y = -0.3; y <= 0.3; y += 0.05) {
      const Eigen::Vector3d p(x, y, 1.3);
      const Eigen::Vector2d expected = arkin::project(intrinsics, p);
      const Eigen::Vector2f got = project_vertex(camera, static_cast<float>(x), static_cast<float>(y), 1.3f);
      worst = std::max(worst, (got.cast<double>() - expected).norm());
    }
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(Rasterizer, InvalidInputsAreStatusesNotCrashes) {
  const MeshSet box = load_box(0.4f);
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(320, 240);
  Frame frame(640, 480);
  const Pose3 pose = Pose3::translation({0, 0, 2});
  EXPECT_EQ(target.begin_frame(640, 480, camera.far_m).code(), arkin::StatusCode::kCapacityExceeded);
  EXPECT_FALSE(draw_meshes(box, {&pose, 1}, camera, DrawOptions{}, target, frame.view()).is_ok());
  RasterTarget good(640, 480);
  ASSERT_TRUE(good.begin_frame(640, 480, camera.far_m).is_ok());
  EXPECT_EQ(draw_meshes(box, {}, camera, DrawOptions{}, good, frame.view()).code(),
            arkin::StatusCode::kInvalidArgument);
  Pose3 bad = pose;
  bad.t.x() = std::nan("");
  EXPECT_EQ(draw_meshes(box, {&bad, 1}, camera, DrawOptions{}, good, frame.view()).code(),
            arkin::StatusCode::kInvalidArgument);
  RasterTarget few(640, 480, 4);
  ASSERT_TRUE(few.begin_frame(640, 480, camera.far_m).is_ok());
  EXPECT_EQ(draw_meshes(box, {&pose, 1}, camera, DrawOptions{}, few, frame.view()).code(),
            arkin::StatusCode::kCapacityExceeded);
  EXPECT_FALSE(make_render_camera(arkin::CameraIntrinsics{}, 0.0, 1.0).has_value());
}

// The pixels of a VRML text drawn with the camera 2 m in front of the origin, looking along +z.
std::vector<Rgb8> draw_vrml(const std::string& text, RenderStats* stats = nullptr,
                            Shading shading = Shading::kGouraud) {
  MeshSetBuilder builder;
  const LoadReport r = load_vrml_string(text, "scene.wrl", "", builder);
  EXPECT_TRUE(r.ok) << r.error;
  const MeshSet set = builder.build();
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480, set.vertices().size() + 1);
  Frame frame(640, 480);
  const Pose3 pose = Pose3::from_axis_angle({1, 0.3, 0}, 0.5, {0, 0, 4});
  EXPECT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
  DrawOptions options;
  options.shading = shading;
  EXPECT_TRUE(draw_meshes(set, {&pose, 1}, camera, options, target, frame.view(), stats).is_ok());
  return frame.pixels;
}

// A USE draws the stored mesh through its own transform: the same picture as a copy written out in the file,
// for a plain move, a rotation, a mirroring non-uniform scale and a USE under another Material.
TEST(Rasterizer, InstancesDrawLikeCopies) {
  const std::string head = "#VRML V2.0 utf8\n";
  const std::string faces =
      "IndexedFaceSet { coord Coordinate { point [ 0 0 0, 0.4 0 0, 0.4 0.3 0, 0 0.3 0, 0 0 0.2, "
      "0.4 0 0.2, 0.4 0.3 0.2, 0 0.3 0.2 ] } coordIndex [ 0 3 2 1 -1 4 5 6 7 -1 0 1 5 4 -1 1 2 "
      "6 5 -1 2 3 7 6 -1 3 0 4 7 -1 ] }";
  const std::string blue = "appearance Appearance { material Material { diffuseColor 0.2 0.6 0.9 } }";
  const std::string red = "appearance Appearance { material Material { diffuseColor 1 0 0 } }";
  const std::string places[] = {"translation -0.8 0.3 0", "translation 0.5 -0.4 0.2 rotation 0 1 1 0.7",
                                "translation 0.6 0.4 0 scale -1 2 0.5"};
  std::string instanced = head + "DEF P Shape { " + blue + " geometry DEF G " + faces + " }\n";
  std::string copied = head + "Shape { " + blue + " geometry " + faces + " }\n";
  for (const std::string& place : places) {
    instanced += "Transform { " + place + " children USE P }\n";
    copied += "Transform { " + place + " children Shape { " + blue + " geometry " + faces + " } }\n";
  }
  instanced += "Transform { translation -0.5 -0.6 0 children Shape { " + red + " geometry USE G } }\n";
  copied += "Transform { translation -0.5 -0.6 0 children Shape { " + red + " geometry " + faces + " } }\n";
  for (const Shading shading : {Shading::kGouraud, Shading::kFlat}) {
    RenderStats a, b;
    const std::vector<Rgb8> pa = draw_vrml(instanced, &a, shading), pb = draw_vrml(copied, &b, shading);
    EXPECT_EQ(a.triangles_in, b.triangles_in);
    EXPECT_EQ(a.triangles_in, 5u * 12u);
    EXPECT_GT(a.triangles_culled, 0u);
    EXPECT_EQ(a.triangles_culled, b.triangles_culled);  // the mirrored copy culls its back faces too
    int covered = 0, differ = 0, red = 0;
    for (std::size_t i = 0; i < pa.size(); ++i) {
      covered += pb[i].r + pb[i].g + pb[i].b > 0 ? 1 : 0;
      red += pa[i].r > 60 && pa[i].g == 0 && pa[i].b == 0 ? 1 : 0;
      const int d = std::abs(pa[i].r - pb[i].r) + std::abs(pa[i].g - pb[i].g) + std::abs(pa[i].b - pb[i].b);
      differ += d > 6 ? 1 : 0;  // float rounding of a composed vs a baked transform moves edges by a pixel at most
    }
    EXPECT_GT(covered, 10000);
    EXPECT_GT(red, 500);  // the USE under the red Material is red
    EXPECT_LT(differ, covered / 100) << "covered " << covered;
  }
}

// IndexedLineSet and PointSet are drawn 1 px wide in their VRML97 colours, behind nearer triangles.
TEST(Rasterizer, LinesAndPointsAreDrawnDepthTested) {
  MeshSetBuilder builder;
  const LoadReport r = load_vrml_file(std::string(ARKIN_RENDER_TEST_DATA) + "/lines_points.wrl", builder);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.warnings.size(), 1u);  // Text only
  EXPECT_NE(r.warnings[0].find("Text"), std::string::npos) << r.warnings[0];
  const MeshSet set = builder.build();
  ASSERT_EQ(set.lines().size(), 2u + 2u);
  ASSERT_EQ(set.points().size(), 2u);
  const RenderCamera camera = test::vga_camera();  // f 600, centre (319.5, 239.5)
  RasterTarget target(640, 480, set.vertices().size());
  Frame frame(640, 480);
  const Pose3 pose = Pose3::translation({0, 0, 2});
  ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
  RenderStats stats;
  ASSERT_TRUE(draw_meshes(set, {&pose, 1}, camera, DrawOptions{}, target, frame.view(), &stats).is_ok());
  EXPECT_EQ(stats.lines_drawn, 4u);
  EXPECT_EQ(stats.points_drawn, 2u);
  // The red line: y 0.035 m at 2 m projects to row 250, x -0.5..0.5 m to columns 169.5..469.5.
  const Rgb8 red{255, 0, 0};
  int red_pixels = 0;
  for (int x = 0; x < 640; ++x) {
    const Rgb8 p = frame.at(x, 250);
    red_pixels += p.r == red.r && p.g == red.g && p.b == red.b ? 1 : 0;
    if (x < 270 || x > 370) {
      EXPECT_EQ(frame.at(x, 247).r, 0) << x;  // 1 px wide: nothing three rows away (beside the box)
    }
  }
  // The box's front face, 1.4 m away, hides 2 x 0.1 m x 600 / 1.4 = 85.7 px of the line's 301.
  EXPECT_NEAR(red_pixels, 301 - 86, 2);
  EXPECT_EQ(frame.at(200, 250).r, 255);
  EXPECT_EQ(frame.at(440, 250).r, 255);
  EXPECT_NE(frame.at(320, 250).g, 0);  // the grey box in front, not the line
  EXPECT_EQ(frame.at(150, 250).r, 0);  // beyond the line's end
  // Points: (0.205, -0.105) -> (381, 208) green, (-0.205, -0.105) -> (258, 208) blue.
  EXPECT_EQ(frame.at(381, 208).g, 255);
  EXPECT_EQ(frame.at(381, 208).r, 0);
  EXPECT_EQ(frame.at(258, 208).b, 255);
  EXPECT_EQ(frame.at(382, 208).g, 0);
  // colorPerVertex FALSE: one colour per polyline through colorIndex (magenta, then yellow), rows 149.5 and 119.5.
  const Rgb8 magenta = frame.at(320, 150), yellow = frame.at(320, 120);
  EXPECT_TRUE(magenta.r == 255 && magenta.g == 0 && magenta.b == 255) << int(magenta.r) << " " << int(magenta.g);
  EXPECT_TRUE(yellow.r == 255 && yellow.g == 255 && yellow.b == 0) << int(yellow.r) << " " << int(yellow.b);

  // A line index out of range is an error with its position.
  MeshSetBuilder bad;
  const LoadReport e = load_vrml_string(
      "#VRML V2.0 utf8\nShape { geometry IndexedLineSet { coord Coordinate { point [ 0 0 0 ] } coordIndex [ 0 3 ] } }",
      "bad_lines.wrl", "", bad);
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.error.find("bad_lines.wrl:2:"), std::string::npos) << e.error;
  EXPECT_NE(e.error.find("coordIndex 3 out of range"), std::string::npos) << e.error;
}

// VRML97 LOD: every level is stored; each frame draws the one the camera's distance to the centre picks.
TEST(Rasterizer, LodLevelIsPickedPerFrameByDistance) {
  MeshSetBuilder builder;
  const LoadReport r = load_vrml_file(std::string(ARKIN_RENDER_TEST_DATA) + "/lod_levels.wrl", builder);
  ASSERT_TRUE(r.ok) << r.error;
  const MeshSet set = builder.build();
  ASSERT_EQ(set.lods().size(), 1u);
  EXPECT_EQ(set.lods()[0].level_count, 3u);  // the fourth level lies beyond range + 1
  EXPECT_EQ(set.instances().size(), 3u);
  EXPECT_FLOAT_EQ(set.lods()[0].center[2], 0.0f);  // the Transform applies to the centre
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480, set.vertices().size());
  Frame frame(640, 480);
  struct Case {
    double distance;
    Rgb8 centre;
    std::uint32_t lines;
  };
  for (const Case& c : {Case{2.0, {255, 0, 0}, 0}, Case{2.99, {255, 0, 0}, 0}, Case{3.01, {0, 255, 0}, 0},
                        Case{5.0, {0, 255, 0}, 0}, Case{8.0, {0, 0, 255}, 1}, Case{40.0, {0, 0, 255}, 1}}) {
    SCOPED_TRACE(c.distance);
    std::fill(frame.pixels.begin(), frame.pixels.end(), Rgb8{0, 0, 0});
    const Pose3 pose = Pose3::translation({0, 0, c.distance});
    ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
    RenderStats stats;
    ASSERT_TRUE(draw_meshes(set, {&pose, 1}, camera, DrawOptions{}, target, frame.view(), &stats).is_ok());
    EXPECT_EQ(stats.triangles_in, 12u);  // one level's box, never two
    EXPECT_EQ(stats.lines_drawn, c.lines);
    const Rgb8 p = frame.at(320, 240);
    EXPECT_EQ(p.r, c.centre.r);
    EXPECT_EQ(p.g, c.centre.g);
    EXPECT_EQ(p.b, c.centre.b);
  }
  // The choice follows the body's pose: the same distance sideways picks the same level.
  const Pose3 side = Pose3::translation({4.0, 0, 3.0});  // 5 m from the centre
  ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
  RenderStats stats;
  ASSERT_TRUE(draw_meshes(set, {&side, 1}, camera, DrawOptions{}, target, frame.view(), &stats).is_ok());
  EXPECT_EQ(stats.lines_drawn, 0u);
  EXPECT_EQ(stats.meshes_rejected + stats.triangles_in / 12u, 1u);
}

// Planes from the scene's extent: a 1 cm part 1 cm in front of the camera lies wholly before the old fixed
// near plane (2 cm), a 100 m model 100 m away wholly beyond a 20 m far plane; fitted planes draw both.
TEST(Rasterizer, PlanesFromTheExtentDrawMillimetreAndLargeModels) {
  struct Case {
    float size;
    double distance;
  };
  for (const Case& c : {Case{0.01f, 0.0145}, Case{100.0f, 150.0}}) {
    SCOPED_TRACE(c.size);
    const MeshSet box = load_box(c.size);
    const Pose3 pose = Pose3::translation({0, 0, c.distance});
    const RenderCamera fixed = test::vga_camera(0.02, 20.0);
    const SceneExtent extent = scene_extent(box, {&pose, 1});
    EXPECT_NEAR(extent.size_m, c.size, 1e-5 * c.size);
    const RenderCamera fitted = with_planes(fixed, near_far_for(extent));
    EXPECT_LT(fitted.near_m, extent.nearest_z);
    EXPECT_GT(fitted.far_m, extent.farthest_z);
    RasterTarget target(640, 480);
    Frame frame(640, 480);
    RenderStats before, after;
    ASSERT_TRUE(target.begin_frame(640, 480, fixed.far_m).is_ok());
    ASSERT_TRUE(draw_meshes(box, {&pose, 1}, fixed, DrawOptions{}, target, frame.view(), &before).is_ok());
    ASSERT_TRUE(target.begin_frame(640, 480, fitted.far_m).is_ok());
    ASSERT_TRUE(draw_meshes(box, {&pose, 1}, fitted, DrawOptions{}, target, frame.view(), &after).is_ok());
    EXPECT_EQ(before.pixels_written, 0u);
    EXPECT_GT(after.pixels_written, 10000u);  // the box's front face fills a third of the frame
  }
}

TEST(Rasterizer, DrawingAndOverlaysDoNotAllocate) {
  ASSERT_TRUE(arkin::heap_guard::active());
  const MeshSet box = load_box(0.4f);
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480);
  Frame frame(640, 480);
  const Pose3 pose = Pose3::from_axis_angle({1, 1, 0}, 0.6, {0, 0, 0.3});  // crosses the near plane too
  std::array<BodyStyle, 1> styles{};
  styles[0].override_color = true;
  styles[0].color = {255, 0, 0};
  DrawOptions options;
  options.body_styles = styles;
  arkin::heap_guard::Scope guard;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
    ASSERT_TRUE(draw_meshes(box, {&pose, 1}, camera, options, target, frame.view()).is_ok());
    DrawOptions ghost = options;
    ghost.alpha = 0.4f;
    ASSERT_TRUE(draw_meshes(box, {&pose, 1}, camera, ghost, target, frame.view()).is_ok());
    draw_axes(frame.view(), camera, Pose3::translation({0, 0, 1}), 0.1, 2.0f, "base");
    draw_arrow(frame.view(), camera, {0, 0, 1}, {3, -2, 0.5}, ArrowStyle{});
    draw_text(frame.view(), 10, 10, "q1 = 0.52 rad", TextStyle{});
    draw_bar(frame.view(), 10, 30, 100, 8, 0.3, -1.0, 1.0, "q1");
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(Rasterizer, DrawingInstancesLinesAndPointsDoesNotAllocate) {
  ASSERT_TRUE(arkin::heap_guard::active());
  MeshSetBuilder builder;
  ASSERT_TRUE(load_vrml_file(std::string(ARKIN_RENDER_TEST_DATA) + "/cad_corpus/heavy_use.wrl", builder).ok);
  ASSERT_TRUE(load_vrml_file(std::string(ARKIN_RENDER_TEST_DATA) + "/lines_points.wrl", builder).ok);
  ASSERT_TRUE(load_vrml_file(std::string(ARKIN_RENDER_TEST_DATA) + "/lod_levels.wrl", builder).ok);
  ASSERT_EQ(builder.lod_count(), 1u);
  const MeshSet set = builder.build();
  ASSERT_GT(set.instances().size(), set.meshes().size());
  const RenderCamera camera = test::vga_camera();
  RasterTarget target(640, 480, set.vertices().size());
  Frame frame(640, 480);
  const Pose3 pose = Pose3::from_axis_angle({1, 0, 0}, 0.3, {-0.2, -0.4, 1.2});
  RenderStats stats;
  arkin::heap_guard::Scope guard;
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(target.begin_frame(640, 480, camera.far_m).is_ok());
    ASSERT_TRUE(draw_meshes(set, {&pose, 1}, camera, DrawOptions{}, target, frame.view(), &stats).is_ok());
    DrawOptions ghost;
    ghost.alpha = 0.4f;
    ASSERT_TRUE(draw_meshes(set, {&pose, 1}, camera, ghost, target, frame.view()).is_ok());
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(stats.pixels_written, 0u);
  EXPECT_GT(stats.lines_drawn, 0u);
}

}  // namespace
