// Detector behaviour on synthetic frames with ground truth, adversarial frames, caps, errors, determinism, and
// the no-heap guarantee.
#include "vision/detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <tuple>
#include <vector>

#include "base/heap_guard.hpp"
#include "tests/vision/photo_scenes.hpp"
#include "vision/refine.hpp"
#include "vision/segmentation.hpp"
#include "vision/synthetic.hpp"
#include "vision/threshold.hpp"

namespace arkin::vision {
namespace {

class DetectorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    family = find_family("tag36h11");
    ASSERT_NE(family, nullptr);
    ASSERT_TRUE(make_detector(*family, DetectorParams{}, detector.get()).is_ok());
  }
  ImageView<Gray8> frame() { return {pixels.data(), 640, 480}; }
  void render(const SyntheticScene& scene) { ASSERT_TRUE(render_synthetic(scene, *synth, frame(), &truth).is_ok()); }

  const MarkerFamily* family = nullptr;
  std::unique_ptr<Detector> detector = std::make_unique<Detector>();
  std::unique_ptr<DetectorWorkspace> ws = std::make_unique<DetectorWorkspace>();
  std::unique_ptr<SyntheticWorkspace> synth = std::make_unique<SyntheticWorkspace>();
  std::vector<Gray8> pixels = std::vector<Gray8>(640 * 480);
  SyntheticTruth truth;
};

struct Score {
  int truths = 0, matched = 0, false_positives = 0;
  double corner_sq = 0.0;
  int corners = 0;
  [[nodiscard]] double rms() const { return corners > 0 ? std::sqrt(corner_sq / corners) : 0.0; }
};

void score(const SyntheticTruth& truth, const Detections& d, Score* s) {
  std::vector<bool> used(d.markers.size(), false);
  for (const MarkerTruth& t : truth) {
    if (!t.in_frame) continue;
    ++s->truths;
    for (std::size_t i = 0; i < d.markers.size(); ++i) {
      if (used[i] || d.markers[i].id != t.id) continue;
      double e = 0.0;
      for (int j = 0; j < 4; ++j) e += (d.markers[i].corners[j] - t.corners[j]).squaredNorm();
      if (e > 4.0 * 4.0) continue;  // > ~2 px per corner: not this marker
      used[i] = true;
      ++s->matched;
      s->corner_sq += e;
      s->corners += 4;
      break;
    }
  }
  for (bool u : used) s->false_positives += u ? 0 : 1;
}

TEST_F(DetectorTest, EasySetFindsEveryMarkerWithSubpixelCorners) {
  Score s;
  for (int i = 0; i < 40; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kEasy, *family, 7000 + i, &scene);
    render(scene);
    const Detections& d = detect(*detector, *ws, frame());
    EXPECT_TRUE(d.status.is_ok()) << d.status.message();
    score(truth, d, &s);
  }
  EXPECT_GT(s.truths, 60);
  EXPECT_EQ(s.matched, s.truths);
  EXPECT_EQ(s.false_positives, 0);
  EXPECT_LT(s.rms(), 0.08);  // target for the easy set
}

TEST_F(DetectorTest, HardSetKeepsMostMarkersAndNoFalseIds) {
  Score s;
  for (int i = 0; i < 40; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kHard, *family, 8000 + i, &scene);
    render(scene);
    score(truth, detect(*detector, *ws, frame()), &s);
  }
  EXPECT_GT(s.truths, 60);
  // Measured ~88 % recall and 0.29 px here (bench/vision reports the 250-frame figures); floors catch regressions.
  EXPECT_GE(s.matched, s.truths * 70 / 100);
  EXPECT_EQ(s.false_positives, 0);
  EXPECT_LT(s.rms(), 0.35);
}

TEST_F(DetectorTest, EmptyClutterGivesNoDetections) {
  int detections = 0;
  for (int i = 0; i < 150; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kEmpty, *family, 9000 + i, &scene);
    render(scene);
    detections += static_cast<int>(detect(*detector, *ws, frame()).markers.size());
  }
  EXPECT_EQ(detections, 0);
}

TEST_F(DetectorTest, MotionBlurredAndDistortedMarkersAreFound) {
  SyntheticScene scene;
  scene.family = family;
  scene.camera.distortion = {-0.12, 0.03, 0.001, -0.001, 0.0};
  scene.motion_blur_px = 3.0;
  scene.motion_angle_rad = 0.4;
  scene.noise_sigma = 2.0;
  for (int k = 0; k < 4; ++k) {
    SyntheticMarker m;
    m.id = 11 * k + 3;
    const int row = k / 2, column = k % 2;
    m.T_cam_marker = marker_pose_for_pixel(scene.camera, 140.0 + 360.0 * column, 120.0 + 240.0 * row, 90.0, 0.05,
                                           0.7 * k, 0.4, 0.5 * k);
    ASSERT_TRUE(scene.markers.push_back(m));
  }
  render(scene);
  Score s;
  score(truth, detect(*detector, *ws, frame()), &s);
  EXPECT_EQ(s.matched, 4);
  EXPECT_LT(s.rms(), 0.5);  // distortion bends the edges: a straight-line fit is a little off
}

TEST_F(DetectorTest, OccludedMarkerIsNeverReportedWithAWrongId) {
  for (int i = 0; i < 20; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kEasy, *family, 7500 + i, &scene);
    scene.occlusion = 0.15 + 0.015 * i;
    render(scene);
    const Detections& d = detect(*detector, *ws, frame());
    for (const Detection& m : d.markers) {
      bool known = false;
      for (const MarkerTruth& t : truth) known = known || t.id == m.id;
      EXPECT_TRUE(known) << "frame " << i << " id " << m.id;
    }
  }
}

TEST_F(DetectorTest, SameFrameGivesBitIdenticalResults) {
  SyntheticScene scene;
  make_scene(SceneSet::kHard, *family, 8123, &scene);
  scene.markers.clear();
  SyntheticScene easy;
  make_scene(SceneSet::kEasy, *family, 7001, &easy);
  scene.markers = easy.markers;  // hard optics, markers that are found
  render(scene);
  const Detections first = detect(*detector, *ws, frame());
  auto other = std::make_unique<DetectorWorkspace>();
  const Detections& second = detect(*detector, *other, frame());
  ASSERT_EQ(first.markers.size(), second.markers.size());
  ASSERT_GT(first.markers.size(), 0U);
  for (std::size_t i = 0; i < first.markers.size(); ++i) {
    EXPECT_EQ(first.markers[i].id, second.markers[i].id);
    // The bits, not the values: run to run the corners must be identical.
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
    EXPECT_EQ(std::memcmp(first.markers[i].corners.data(), second.markers[i].corners.data(),
                          sizeof(first.markers[i].corners)),
              0);
  }
  EXPECT_EQ(std::memcmp(&first.work, &second.work, sizeof(WorkCounter)), 0);
}

void expect_within(const WorkCounter& w, const WorkCounter& b) {
  EXPECT_LE(w.pixels_visited, b.pixels_visited);
  EXPECT_LE(w.runs, b.runs);
  EXPECT_LE(w.components, b.components);
  EXPECT_LE(w.candidates, b.candidates);
  EXPECT_LE(w.contour_points, b.contour_points);
  EXPECT_LE(w.quads, b.quads);
  EXPECT_LE(w.retraced, b.retraced);
  EXPECT_LE(w.decode_attempts, b.decode_attempts);
  EXPECT_LE(w.second_reads, b.second_reads);
  EXPECT_LE(w.corner_refits, b.corner_refits);
}

// Adversarial frames: each ends with a status inside the caps, with no heap use and bounded work.
TEST_F(DetectorTest, AdversarialFramesStayWithinCapsWithoutHeap) {
  ASSERT_TRUE(heap_guard::active());
  const WorkCounter bound = work_bound(detector->params, 640, 480);
  ImageView<Gray8> f = frame();
  std::uint32_t lcg = 1;
  auto fill = [&](int kind) {
    for (int y = 0; y < 480; ++y) {
      for (int x = 0; x < 640; ++x) {
        Gray8 v = 0;
        switch (kind) {
          case 0: v = 0; break;    // all black
          case 1: v = 255; break;  // all white
          case 2:
            lcg = lcg * 1664525U + 1013904223U;
            v = static_cast<Gray8>(lcg >> 24);
            break;                                                  // noise
          case 3: v = (x & 1) ? 255 : 0; break;                     // 1-px vertical stripes
          case 4: v = (y & 1) ? 255 : 0; break;                     // 1-px horizontal stripes
          case 5: v = ((x ^ y) & 1) ? 255 : 0; break;               // 1-px checkerboard
          case 6: v = (x % 10 < 7 && y % 10 < 7) ? 0 : 255; break;  // 64 x 48 grid of tiny squares
          default: break;
        }
        f.at(x, y) = v;
      }
    }
  };
  for (int kind = 0; kind <= 7; ++kind) {
    if (kind < 7) {
      fill(kind);
    } else {
      SyntheticScene scene;  // maximum clutter
      scene.family = family;
      scene.clutter_shapes = static_cast<int>(limits::kMaxClutterShapes);
      scene.noise_sigma = 6.0;
      render(scene);
    }
    heap_guard::Scope guard;
    const Detections& d = detect(*detector, *ws, f);
    EXPECT_EQ(guard.allocations(), 0U) << "kind " << kind;
    EXPECT_TRUE(d.status.is_ok() || d.status.code() == StatusCode::kCapacityExceeded) << kind;
    EXPECT_EQ(d.markers.size(), 0U) << "kind " << kind;
    expect_within(d.work, bound);
    EXPECT_EQ(d.work.pixels_visited, 2 * 640 * 480);
  }
}

// Adds `d`'s markers whose id is in view (`truth`) to *right and the others to *wrong.
void count_ids(const Detections& d, const SyntheticTruth& truth, int* right, int* wrong) {
  for (const Detection& m : d.markers) {
    bool in_view = false;
    for (const MarkerTruth& t : truth) in_view = in_view || t.id == m.id;
    *(in_view ? right : wrong) += 1;
  }
}

// Tags of 12-20 px (1.5-2.5 px per cell) whose first read matches no code are read again, sharper; the second
// reads never lose a tag nor give a wrong id, and stop at max_small_second_reads with a status.
TEST_F(DetectorTest, SmallQuadsGetASharperSecondReadWithinABudget) {
  DetectorParams off;
  off.small_read_sharpening = 0.0;
  auto first_only = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, off, first_only.get()).is_ok());
  int found = 0, found_first_only = 0, wrong = 0, busiest = -1;
  std::int64_t most_reads = 0;
  for (int i = 0; i < 30; ++i) {
    SyntheticScene scene;
    photo::make_photo_scene(photo::Condition::kTinyTags, *family, i, &scene);
    render(scene);
    const auto count = [&](const Detections& d, int* n) { count_ids(d, truth, n, &wrong); };
    heap_guard::Scope guard;
    const Detections& d = detect(*detector, *ws, frame());
    EXPECT_EQ(guard.allocations(), 0U);
    EXPECT_TRUE(d.status.is_ok()) << d.status.message();
    expect_within(d.work, work_bound(detector->params, 640, 480));
    if (d.work.second_reads > most_reads) most_reads = d.work.second_reads, busiest = i;
    count(d, &found);
    count(detect(*first_only, *ws, frame()), &found_first_only);
  }
  // Never fewer; measured 149 against 147 of 180 on x86-64, 142 either way on aarch64 under qemu (the frames'
  // small tags differ with the platform's libm).
  EXPECT_GE(found, found_first_only);
  EXPECT_EQ(wrong, 0);
  ASSERT_GE(most_reads, 2);
  DetectorParams one;
  one.max_small_second_reads = 1;
  auto budget = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, one, budget.get()).is_ok());
  SyntheticScene scene;
  photo::make_photo_scene(photo::Condition::kTinyTags, *family, busiest, &scene);
  render(scene);
  const Detections& d = detect(*budget, *ws, frame());
  EXPECT_EQ(d.status.code(), StatusCode::kCapacityExceeded) << d.status.message();
  EXPECT_TRUE(d.capped);
  EXPECT_EQ(d.work.second_reads, 1);
}

// The steep 80-tag sheet (tags 100-120 px wide, 14-60 px tall, defocused): a thin quad's farthest-point corners can
// land mid-side; the second fit (refit_quad_corners) moves them to the inscribed quad's largest area. It never loses
// a tag, never gives a wrong id, runs without heap and within its bound.
TEST_F(DetectorTest, ThinQuadsGetASecondCornerFitWithoutHeap) {
  DetectorParams off;
  off.refit_quad_corners = false;
  auto first_fit = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, off, first_fit.get()).is_ok());
  auto big = std::make_unique<DetectorWorkspace>(1920, 1080);
  std::vector<Gray8> sheet(1920 * 1080);
  ImageView<Gray8> f(sheet.data(), 1920, 1080);
  int found = 0, found_first_fit = 0, wrong = 0;
  std::int64_t refits = 0;
  for (int i = 0; i < photo::frame_count(photo::Condition::kSteepSheet, 30); ++i) {
    SyntheticScene scene;
    photo::make_photo_scene(photo::Condition::kSteepSheet, *family, i, &scene);
    ASSERT_TRUE(render_synthetic(scene, *synth, f, &truth).is_ok());
    const auto count = [&](const Detections& d, int* n) { count_ids(d, truth, n, &wrong); };
    heap_guard::Scope guard;
    const Detections& d = detect(*detector, *big, f);
    EXPECT_EQ(guard.allocations(), 0U);
    EXPECT_TRUE(d.status.is_ok()) << d.status.message();
    expect_within(d.work, work_bound(detector->params, 1920, 1080));
    refits += d.work.corner_refits;
    count(d, &found);
    const Detections& without = detect(*first_fit, *big, f);
    EXPECT_EQ(without.work.corner_refits, 0);
    count(without, &found_first_fit);
  }
  // Measured on x86-64: 773 against 769 of the 800 tags (778 in view), 4 more of the sheet's thinnest rows (the
  // cross builds compute bit for bit the same).
  EXPECT_GT(found, found_first_fit);
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(refits, 0);
  std::printf("steep sheet: %d with the second corner fit, %d without, %lld contours fitted twice\n", found,
              found_first_fit, static_cast<long long>(refits));
}

// The steep sheet's last miss (frame 9, id 172: 88 x 18 px): the blur thins the border near the top-right corner,
// and the component's outline there is blunted into a short edge (80, 3)-(85, 4) almost parallel to the diagonal
// (0, 0)-(87, 16). Its far end (85, 4), the true corner, lies 1012 from the diagonal (twice the triangle's area), its
// near end (80, 3) 1019: the farthest point is the wrong end, the short side from there passes 3.9 px from (85, 4)
// (2.9 px allowed) and neither the contour's quad, its corner refit nor the hull's quad fits. Here that outline filled,
// on white: the quad fit tries the ends of the near-tied points (within 1/64) as corners and keeps the one whose sides
// fit.
TEST_F(DetectorTest, BluntedCornerOfAThinQuadIsTheNearTiedPointWhoseSidesFit) {
  DetectorParams traced;
  traced.refine_corners = false;  // the quads as fitted
  auto d = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, traced, d.get()).is_ok());
  // The outline (convex, clockwise on screen), from the component's convex hull, at (120, 200).
  const int outline[][2] = {{0, 0},   {19, 0}, {80, 3}, {85, 4}, {86, 8}, {87, 14}, {87, 16}, {86, 17}, {82, 17},
                            {14, 14}, {6, 13}, {5, 12}, {4, 10}, {3, 8},  {2, 6},   {1, 4},   {0, 2},   {0, 1}};
  const int n = static_cast<int>(std::size(outline));
  const int ox = 120, oy = 200;
  ImageView<Gray8> f = frame();
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      bool inside = true;
      for (int k = 0; k < n && inside; ++k) {
        const int* a = outline[k];
        const int* b = outline[(k + 1) % n];
        inside = (b[0] - a[0]) * (y - oy - a[1]) - (b[1] - a[1]) * (x - ox - a[0]) >= 0;
      }
      f.at(x, y) = inside ? 20 : 235;
    }
  }
  heap_guard::Scope guard;
  const Detections& r = detect(*d, *ws, f);
  EXPECT_EQ(guard.allocations(), 0U);
  ASSERT_TRUE(r.status.is_ok()) << r.status.message();
  EXPECT_EQ(r.work.candidates, 1);
  EXPECT_EQ(r.work.corner_refits, 1);
  ASSERT_EQ(ws->quads.size(), 1U);
  // Corners on the outline's points (0, 0), (85, 4), (87, 16), (6, 13), each moved 0.7 px outward.
  const Eigen::Vector2d want[4] = {{0, 0}, {85, 4}, {87, 16}, {6, 13}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d c = ws->quads[0].corners[k] - Eigen::Vector2d(ox, oy);
    EXPECT_LT((c - want[k]).norm(), 0.75) << k << ": " << c.transpose();
  }
  expect_within(r.work, work_bound(traced, 640, 480));
}

// A tag seen at 75 deg, defocused, whose traced corner lies thin cells inward along the short side (as the contour
// cuts a steep tag's blurred corner: the steep sheet lost 3 tags so). 0.8 cells off, the first pass's edge points
// along the long side put the corner back where it is, a move beyond the plausible (1.4 times) that a second pass
// from there confirms (it was dropped as `refine`); 1.6 cells off, the long side finds too few edge points and its
// ends are found along the short sides' border columns (it kept its traced line, 5 px off at that corner). The same
// quad traced where it is needs neither.
TEST_F(DetectorTest, SteepTagsTracedCornerOffItsThinCellIsRetracedNotDropped) {
  SyntheticScene scene;
  scene.family = family;
  scene.clutter_shapes = 0;
  scene.defocus_radius_px = 1.2;
  SyntheticMarker m;
  m.id = 11;
  m.T_cam_marker = marker_pose_for_pixel(scene.camera, 320.0, 240.0, 110.0, 0.05, 0.03, 75.0 * M_PI / 180.0, 0.0);
  (void)scene.markers.push_back(m);
  render(scene);
  const MarkerTruth& t = truth[0];
  const int cells = family->cells_per_side();
  const double thin_cell = 0.5 * ((t.corners[3] - t.corners[0]).norm() + (t.corners[2] - t.corners[1]).norm()) / cells;
  ASSERT_LT(thin_cell, 4.0);  // cells a quarter as high as wide
  for (const double cells_off : {0.0, 0.8, 1.6}) {
    QuadCandidate quad;
    quad.corners = t.corners;
    const Eigen::Vector2d up = (t.corners[0] - t.corners[3]).normalized();
    quad.corners[3] += cells_off * thin_cell * up;  // BL slid up the left side
    quad.side_px = t.side_px;
    bool retraced = true;
    QuadCandidate unretraced = quad;
    const Refinement without = refine_quad(frame(), cells, unretraced, nullptr, false);
    EXPECT_EQ(refine_quad(frame(), cells, quad, &retraced), Refinement::kRefined) << cells_off;
    EXPECT_EQ(retraced, cells_off > 0.0);
    // Without (retrace_corners false): dropped at 0.8 cells; at 1.6 the side kept its traced line, the corner 5 px
    // off.
    EXPECT_EQ(without, cells_off == 0.0  ? Refinement::kRefined
                       : cells_off < 1.0 ? Refinement::kFailed
                                         : Refinement::kPartial);
    if (cells_off > 1.0) {
      EXPECT_GT((unretraced.corners[3] - t.corners[3]).norm(), 2.0);
    }
    for (int k = 0; k < 4; ++k) EXPECT_LT((quad.corners[k] - t.corners[k]).norm(), 0.3) << k << " " << cells_off;
  }
}

// Tags of 12-20 px whose black ring the blur broke: the outer contour dips into the ring and fits no quad; the
// quad of its convex hull (refit_quad_corners, up to 32 rows) finds them without losing one or giving a wrong id.
TEST_F(DetectorTest, SmallRaggedContoursGetTheirHullQuadWithoutHeap) {
  DetectorParams off;
  off.refit_quad_corners = false;
  auto first_fit = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, off, first_fit.get()).is_ok());
  int found = 0, found_first_fit = 0, wrong = 0;
  for (int i = 0; i < 30; ++i) {
    SyntheticScene scene;
    photo::make_photo_scene(photo::Condition::kTinyTags, *family, i, &scene);
    render(scene);
    const auto count = [&](const Detections& d, int* n) { count_ids(d, truth, n, &wrong); };
    heap_guard::Scope guard;
    const Detections& d = detect(*detector, *ws, frame());
    EXPECT_EQ(guard.allocations(), 0U);
    EXPECT_TRUE(d.status.is_ok()) << d.status.message();
    expect_within(d.work, work_bound(detector->params, 640, 480));
    count(d, &found);
    count(detect(*first_fit, *ws, frame()), &found_first_fit);
  }
  // Measured on x86-64: 152 against 149 of 180.
  EXPECT_GT(found, found_first_fit);
  EXPECT_EQ(wrong, 0);
  std::printf("tiny tags: %d with the hull quads, %d without\n", found, found_first_fit);
}

// Zig-zag strokes 30 px long and 7 px tall (text, wires): their contours fit no quad and are thin. A component
// narrower than 2/3 of min_marker_side_px in x or y gets no second fit (no tag the first fit missed was ever that
// narrow); with a smaller min_marker_side_px the same strokes get it.
TEST_F(DetectorTest, NarrowClutterGetsNoSecondFit) {
  ImageView<Gray8> f = frame();
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) f.at(x, y) = 255;
  }
  int strokes = 0;
  for (int oy = 40; oy + 7 < 440; oy += 40) {
    for (int ox = 40; ox + 30 < 600; ox += 60) {
      for (int x = 0; x < 30; ++x) {
        const int yc = x % 8 < 4 ? x % 8 : 8 - x % 8;  // 0..4 and back
        for (int y = yc; y < yc + 3; ++y) f.at(ox + x, oy + y) = 0;
      }
      ++strokes;
    }
  }
  heap_guard::Scope guard;
  const Detections& d = detect(*detector, *ws, f);
  EXPECT_EQ(guard.allocations(), 0U);
  ASSERT_TRUE(d.status.is_ok()) << d.status.message();
  EXPECT_EQ(d.work.candidates, strokes);  // every stroke is traced ...
  EXPECT_EQ(d.work.quads, 0);             // ... and fits no quad
  EXPECT_EQ(d.work.corner_refits, 0);     // 7 px < 2/3 x 12 px: no second fit
  DetectorParams small;
  small.min_marker_side_px = 8;  // 7 px >= 2/3 x 8 px
  auto wide = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, small, wide.get()).is_ok());
  const Detections& e = detect(*wide, *ws, f);
  EXPECT_EQ(e.work.candidates, strokes);
  EXPECT_EQ(e.work.corner_refits, strokes);
  EXPECT_EQ(e.markers.size(), 0U);
}

// Hard-set frames (bench/vision's seeds) whose tag is found only as the hull quad of a thin contour whose corner
// refit failed: at half resolution id 446 in three frames, at full resolution id 240 in one. Without the second
// fit none of them is found.
TEST_F(DetectorTest, ThinContoursWhoseCornerRefitFailsStillGetTheirHullQuad) {
  struct Case {
    int seed, decimate, id;
  };
  for (const Case c : {Case{1041, 2, 446}, Case{1051, 2, 446}, Case{1065, 2, 446}, Case{1196, 1, 240}}) {
    SyntheticScene scene;
    make_scene(SceneSet::kHard, *family, static_cast<std::uint64_t>(c.seed), &scene);
    render(scene);
    const auto finds = [&](bool refit) {
      DetectorParams p;
      p.decimate = c.decimate;
      p.refit_quad_corners = refit;
      auto d = std::make_unique<Detector>();
      EXPECT_TRUE(make_detector(*family, p, d.get()).is_ok());
      const Detections& r = detect(*d, *ws, frame());
      EXPECT_TRUE(r.status.is_ok()) << r.status.message();
      return std::any_of(r.markers.begin(), r.markers.end(), [&](const Detection& m) { return m.id == c.id; });
    };
    EXPECT_TRUE(finds(true)) << "seed " << c.seed;
    EXPECT_FALSE(finds(false)) << "seed " << c.seed;
  }
}

TEST_F(DetectorTest, GridOfTinySquaresHitsTheQuadCapWithAStatus) {
  // 8 px squares on a 10 px pitch are all quad candidates once the size filter admits them: 3072 > kMaxQuads.
  DetectorParams params;
  params.min_marker_side_px = 8;
  auto small = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, params, small.get()).is_ok());
  ImageView<Gray8> f = frame();
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) f.at(x, y) = (x % 10 >= 1 && x % 10 <= 8 && y % 10 >= 1 && y % 10 <= 8) ? 20 : 230;
  }
  heap_guard::Scope guard;
  const Detections& d = detect(*small, *ws, f);
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_EQ(d.status.code(), StatusCode::kCapacityExceeded) << d.status.message();
  EXPECT_EQ(d.work.quads, static_cast<std::int64_t>(limits::kMaxQuads));
  expect_within(d.work, work_bound(params, 640, 480));
}

// Decimate 2: the quads are found at half resolution, the corners refined and the codes read at full resolution,
// so the easy set keeps its recall and its corner accuracy at about half the time (bench/vision).
// A decimated search's corners are ~1 px off at full resolution, and refinement's first pass often moves them beyond
// the plausible: retraced (retrace_corners) instead of dropped, more of the hard set's small tags are found, none with
// a wrong id, without heap and within the work bound.
TEST_F(DetectorTest, RetracedCornersFindMoreOfADecimatedSearchsTagsWithoutHeap) {
  DetectorParams params;
  params.decimate = 2;
  auto half = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, params, half.get()).is_ok());
  params.retrace_corners = false;
  auto half_off = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, params, half_off.get()).is_ok());
  Score on, off;
  std::int64_t retraced = 0;
  for (int i = 0; i < 60; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kHard, *family, 8100 + i, &scene);
    render(scene);
    heap_guard::Scope guard;
    const Detections& d = detect(*half, *ws, frame());
    EXPECT_EQ(guard.allocations(), 0U);
    expect_within(d.work, work_bound(half->params, 640, 480));
    retraced += d.work.retraced;
    score(truth, d, &on);
    const Detections& without = detect(*half_off, *ws, frame());
    EXPECT_EQ(without.work.retraced, 0);
    score(truth, without, &off);
  }
  // Measured on x86-64: 114 against 110 of 154, 17 quads retraced.
  EXPECT_GT(on.matched, off.matched);
  EXPECT_EQ(on.false_positives, 0);
  EXPECT_GT(retraced, 0);
  std::printf("decimated hard set: %d of %d with the retrace, %d without, %lld quads retraced\n", on.matched, on.truths,
              off.matched, static_cast<long long>(retraced));
}

TEST_F(DetectorTest, DecimatedSearchKeepsEasyRecallAndFullResolutionCorners) {
  DetectorParams params;
  params.decimate = 2;
  auto half = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, params, half.get()).is_ok());
  Score easy, full, hard;
  for (int i = 0; i < 40; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kEasy, *family, 7000 + i, &scene);
    render(scene);
    heap_guard::Scope guard;
    const Detections& d = detect(*half, *ws, frame());
    EXPECT_EQ(guard.allocations(), 0U);
    EXPECT_TRUE(d.status.is_ok()) << d.status.message();
    EXPECT_EQ(d.work.pixels_visited, 640 * 480 + 2 * 320 * 240);  // the 2 x 2 average, then the half frame twice
    expect_within(d.work, work_bound(params, 640, 480));
    score(truth, d, &easy);
    score(truth, detect(*detector, *ws, frame()), &full);
  }
  EXPECT_GT(easy.truths, 60);
  EXPECT_EQ(easy.matched, easy.truths);
  EXPECT_EQ(easy.false_positives, 0);
  EXPECT_LT(easy.rms(), 0.08);
  EXPECT_NEAR(easy.rms(), full.rms(), 0.01);  // the same full-resolution refinement
  for (int i = 0; i < 40; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kHard, *family, 8000 + i, &scene);
    render(scene);
    score(truth, detect(*half, *ws, frame()), &hard);
  }
  // 18-58 px markers are 9-29 px at half resolution, many at the edge of being found: measured 70 of 106 (the
  // same on x86-64 and aarch64), against 89 undecimated.
  EXPECT_GE(hard.matched, hard.truths * 55 / 100) << hard.matched << " of " << hard.truths;
  EXPECT_EQ(hard.false_positives, 0);
  int empty_detections = 0;
  for (int i = 0; i < 60; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kEmpty, *family, 9000 + i, &scene);
    render(scene);
    empty_detections += static_cast<int>(detect(*half, *ws, frame()).markers.size());
  }
  EXPECT_EQ(empty_detections, 0);
  // Too small to halve, and a factor that is not offered.
  std::vector<Gray8> small(20 * 20, 128);
  const Detections& tiny = detect(*half, *ws, ImageView<const Gray8>(small.data(), 20, 20));
  EXPECT_EQ(tiny.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(tiny.status.message(), "32x32"), nullptr);
  params.decimate = 3;
  EXPECT_EQ(make_detector(*family, params, half.get()).code(), StatusCode::kInvalidArgument);
}

TEST_F(DetectorTest, ContourBudgetKeepsResultsFoundSoFar) {
  SyntheticScene scene;
  scene.family = family;
  scene.clutter_shapes = 0;
  SyntheticMarker m;
  m.id = 42;
  m.T_cam_marker = marker_pose_for_pixel(scene.camera, 100.0, 100.0, 80.0, 0.05, 0.2, 0.1, 0.0);
  ASSERT_TRUE(scene.markers.push_back(m));
  render(scene);
  // Clutter after the marker in raster order exhausts a small budget; the marker (traced first) is kept.
  ImageView<Gray8> f = frame();
  for (int y = 300; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) f.at(x, y) = ((x / 14 + y / 14) & 1) ? 30 : 220;
  }
  const std::int64_t full = detect(*detector, *ws, f).work.contour_points;
  bool kept = false;
  for (std::int64_t budget = 500; budget < full && !kept; budget += 250) {
    DetectorParams params;
    params.max_contour_points_per_frame = budget;
    auto budgeted = std::make_unique<Detector>();
    ASSERT_TRUE(make_detector(*family, params, budgeted.get()).is_ok());
    heap_guard::Scope guard;
    const Detections& d = detect(*budgeted, *ws, f);
    EXPECT_EQ(guard.allocations(), 0U);
    ASSERT_EQ(d.status.code(), StatusCode::kCapacityExceeded) << budget;
    EXPECT_LE(d.work.contour_points, work_bound(params, 640, 480).contour_points);
    kept = d.markers.size() == 1 && d.markers[0].id == 42;
  }
  EXPECT_TRUE(kept);
}

TEST_F(DetectorTest, EasyFramesDetectWithoutHeap) {
  ASSERT_TRUE(heap_guard::active());
  for (int i = 0; i < 5; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kEasy, *family, 7100 + i, &scene);
    render(scene);
    heap_guard::Scope guard;
    const Detections& d = detect(*detector, *ws, frame());
    EXPECT_EQ(guard.allocations(), 0U);
    EXPECT_GT(d.markers.size(), 0U);
  }
}

TEST_F(DetectorTest, FrameSizesOutsideTheCapacityAreClearErrors) {
  // The default workspace holds 1920 x 1080 in either orientation.
  std::vector<Gray8> big(1921 * 1921, 128);
  const Detections& too_wide = detect(*detector, *ws, ImageView<const Gray8>(big.data(), 1921, 1080));
  EXPECT_EQ(too_wide.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(too_wide.status.message(), "capacity"), nullptr) << too_wide.status.message();
  EXPECT_EQ(detect(*detector, *ws, ImageView<const Gray8>(big.data(), 1920, 1081)).status.code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(detect(*detector, *ws, ImageView<const Gray8>(big.data(), 1200, 1200)).status.code(),
            StatusCode::kInvalidArgument);
  const Detections& tiny = detect(*detector, *ws, ImageView<const Gray8>(big.data(), 15, 15));
  EXPECT_EQ(tiny.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(tiny.status.message(), "smaller"), nullptr);
  EXPECT_EQ(detect(*detector, *ws, ImageView<const Gray8>()).status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(detect(*detector, *ws, ImageView<const Gray8>(big.data(), 1920, 1080)).status.is_ok());
  EXPECT_TRUE(detect(*detector, *ws, ImageView<const Gray8>(big.data(), 1080, 1920)).status.is_ok());
  EXPECT_TRUE(detect(*detector, *ws, ImageView<const Gray8>(big.data(), 16, 16)).status.is_ok());
  // A workspace built for a 640 x 480 camera takes 480 x 640 too, and refuses 1280 x 720.
  auto small = std::make_unique<DetectorWorkspace>(640, 480);
  EXPECT_EQ(small->max_width(), 640);
  EXPECT_TRUE(detect(*detector, *small, ImageView<const Gray8>(big.data(), 480, 640)).status.is_ok());
  EXPECT_EQ(detect(*detector, *small, ImageView<const Gray8>(big.data(), 1280, 720)).status.code(),
            StatusCode::kInvalidArgument);
}

// Three tilted markers across a w x h frame (landscape or portrait), detected with a workspace of that capacity
// and without touching the heap.
void expect_markers_in_large_frame(const MarkerFamily& family, SyntheticWorkspace& synth, int w, int h, int decimate) {
  SyntheticScene scene;
  scene.family = &family;
  scene.camera.width = w;
  scene.camera.height = h;
  scene.camera.fx = scene.camera.fy = 0.8 * std::max(w, h);
  scene.camera.cx = 0.5 * (w - 1);
  scene.camera.cy = 0.5 * (h - 1);
  scene.blur_sigma_px = 0.8;
  scene.noise_sigma = 3.0;
  const bool portrait = h > w;
  for (int k = 0; k < 3; ++k) {
    SyntheticMarker m;
    m.id = 500 + k;
    const double u = portrait ? 0.5 * w : (0.2 + 0.3 * k) * w, v = portrait ? (0.2 + 0.3 * k) * h : 0.5 * h;
    m.T_cam_marker = marker_pose_for_pixel(scene.camera, u, v, 90.0 + 60.0 * k, 0.05, 0.3 * k, 0.4, 1.0);
    ASSERT_TRUE(scene.markers.push_back(m));
  }
  std::vector<Gray8> pixels(static_cast<std::size_t>(w) * h);
  ImageView<Gray8> f(pixels.data(), w, h);
  SyntheticTruth truth;
  ASSERT_TRUE(render_synthetic(scene, synth, f, &truth).is_ok());
  auto ws = std::make_unique<DetectorWorkspace>(w, h);
  DetectorParams params;
  params.decimate = decimate;
  auto d = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(family, params, d.get()).is_ok());
  heap_guard::Scope guard;
  const Detections& found = detect(*d, *ws, f);
  EXPECT_EQ(guard.allocations(), 0U);
  EXPECT_TRUE(found.status.is_ok()) << found.status.message();
  Score s;
  score(truth, found, &s);
  EXPECT_EQ(s.truths, 3);
  EXPECT_EQ(s.matched, 3) << w << "x" << h << " decimate " << decimate;
  EXPECT_EQ(s.false_positives, 0);
  EXPECT_LT(s.rms(), 0.15);
}

TEST_F(DetectorTest, FullHdFramesLandscapeAndPortraitAreDetected) {
  for (int decimate : {1, 2}) {
    expect_markers_in_large_frame(*family, *synth, 1920, 1080, decimate);
    expect_markers_in_large_frame(*family, *synth, 1080, 1920, decimate);
    expect_markers_in_large_frame(*family, *synth, 1280, 720, decimate);
  }
}

// An 80-tag sheet (10 x 8 tags of 40 px at 1280 x 720, two 640 x 720 halves: a scene holds 48 markers) fits the
// default marker cap; a cap of 64 keeps 64, says so in `capped` and the status, and counts the candidates.
TEST_F(DetectorTest, EightyTagSheetFitsTheDefaultCapAndASmallerCapSaysCapped) {
  std::vector<Gray8> sheet(std::size_t{1280} * 720, 128);
  for (int half = 0; half < 2; ++half) {
    SyntheticScene scene;
    scene.family = family;
    scene.camera.width = 640;
    scene.camera.height = 720;
    scene.camera.cx = 319.5;
    scene.camera.cy = 359.5;
    scene.clutter_shapes = 0;
    scene.noise_sigma = 2.0;
    scene.blur_sigma_px = 0.5;
    scene.seed = 21 + static_cast<std::uint64_t>(half);
    for (int r = 0; r < 8; ++r) {
      for (int c = 0; c < 5; ++c) {
        SyntheticMarker m;
        m.id = half * 40 + r * 5 + c;
        m.T_cam_marker =
            marker_pose_for_pixel(scene.camera, 64.0 + 128.0 * c, 45.0 + 90.0 * r, 40.0, 0.05, 0.1 * c, 0.25, 0.7 * r);
        ASSERT_TRUE(scene.markers.push_back(m));
      }
    }
    std::vector<Gray8> part(std::size_t{640} * 720);
    ASSERT_TRUE(render_synthetic(scene, *synth, ImageView<Gray8>(part.data(), 640, 720), nullptr).is_ok());
    for (int y = 0; y < 720; ++y) {
      std::copy_n(part.begin() + std::ptrdiff_t{640} * y, 640, sheet.begin() + std::ptrdiff_t{1280} * y + 640 * half);
    }
  }
  const ImageView<const Gray8> frame(sheet.data(), 1280, 720);
  const Detections& all = detect(*detector, *ws, frame);
  EXPECT_TRUE(all.status.is_ok()) << all.status.message();
  EXPECT_FALSE(all.capped);
  EXPECT_EQ(all.markers.size(), 80U);
  DetectorParams params;
  params.max_markers = 64;
  auto capped = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, params, capped.get()).is_ok());
  const Detections& some = detect(*capped, *ws, frame);
  EXPECT_EQ(some.status.code(), StatusCode::kCapacityExceeded);
  EXPECT_NE(std::strstr(some.status.message(), "max_markers"), nullptr);
  EXPECT_TRUE(some.capped);
  EXPECT_EQ(some.markers.size(), 64U);
  EXPECT_GT(some.rejected.size + some.rejected.shape + some.rejected.code, 0);  // the payload blobs, counted
}

TEST(DetectorParamsTest, InvalidParametersAreRejectedByName) {
  const MarkerFamily& f = *find_family("tag36h11");
  auto d = std::make_unique<Detector>();
  DetectorParams p;
  p.tile_size_px = 2;
  Status s = make_detector(f, p, d.get());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(s.message(), "tile_size_px"), nullptr);
  p = DetectorParams{};
  p.min_marker_side_px = 4;
  s = make_detector(f, p, d.get());
  EXPECT_NE(std::strstr(s.message(), "min_marker_side_px"), nullptr);
  p = DetectorParams{};
  p.raw_binarize_contrast = 0;
  s = make_detector(f, p, d.get());
  EXPECT_NE(std::strstr(s.message(), "raw_binarize_contrast"), nullptr);
  p = DetectorParams{};
  p.max_markers = 257;
  s = make_detector(f, p, d.get());
  EXPECT_NE(std::strstr(s.message(), "max_markers"), nullptr);
}

// The threshold stage runs band by band over a ring of smoothed rows; this is its definition written plainly
// (whole-frame smoothing, tile extremes, 3 x 3 tile dilation, mid-level threshold, unsmoothed pixels where the
// contrast reaches raw_binarize_contrast), for odd frame sizes whose last tile band and column are partial, every
// tile size class, both smoothing settings and the raw rule never, sometimes and always.
std::vector<std::uint8_t> reference_dark(const DetectorParams& p, const std::vector<Gray8>& img, int w, int h) {
  std::vector<int> src(img.begin(), img.end());
  if (p.smooth_before_threshold) {
    auto at = [&](int x, int y) {
      return static_cast<int>(img[static_cast<std::size_t>(std::clamp(y, 0, h - 1) * w + std::clamp(x, 0, w - 1))]);
    };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        int sum = 0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) sum += (2 - std::abs(dx)) * (2 - std::abs(dy)) * at(x + dx, y + dy);
        }
        src[static_cast<std::size_t>(y * w + x)] = (sum + 8) >> 4;
      }
    }
  }
  const int t = p.tile_size_px, tw = (w + t - 1) / t, th = (h + t - 1) / t;
  std::vector<int> tmin(static_cast<std::size_t>(tw * th), 255), tmax(static_cast<std::size_t>(tw * th), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t k = static_cast<std::size_t>((y / t) * tw + x / t);
      tmin[k] = std::min(tmin[k], src[static_cast<std::size_t>(y * w + x)]);
      tmax[k] = std::max(tmax[k], src[static_cast<std::size_t>(y * w + x)]);
    }
  }
  std::vector<std::uint8_t> dark(static_cast<std::size_t>((w + 2) * (h + 2)), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int mn = 255, mx = 0;
      for (int ty = std::max(0, y / t - 1); ty <= std::min(th - 1, y / t + 1); ++ty) {
        for (int tx = std::max(0, x / t - 1); tx <= std::min(tw - 1, x / t + 1); ++tx) {
          mn = std::min(mn, tmin[static_cast<std::size_t>(ty * tw + tx)]);
          mx = std::max(mx, tmax[static_cast<std::size_t>(ty * tw + tx)]);
        }
      }
      const int threshold = mx - mn < p.min_contrast ? 0 : (mn + mx + 1) / 2;
      // High-contrast neighbourhoods binarise the unsmoothed pixel.
      const bool raw = p.smooth_before_threshold && mx - mn >= p.raw_binarize_contrast;
      const int v = raw ? img[static_cast<std::size_t>(y * w + x)] : src[static_cast<std::size_t>(y * w + x)];
      dark[static_cast<std::size_t>((y + 1) * (w + 2) + x + 1)] = v < threshold;
    }
  }
  return dark;
}

TEST_F(DetectorTest, BandedThresholdEqualsItsPlainDefinition) {
  SyntheticScene scene;
  make_scene(SceneSet::kEasy, *family, 3, &scene);
  render(scene);
  // A crop with a partial last tile band and column for every tile size, and one narrower than a tile (a band of
  // one tile: the dilation along the band has no neighbour).
  for (const auto& [x0, w, h] : {std::tuple{200, 203, 157}, std::tuple{210, 3, 41}}) {
    std::vector<Gray8> crop(static_cast<std::size_t>(w * h));
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x)
        crop[static_cast<std::size_t>(y * w + x)] = pixels[static_cast<std::size_t>((y + 150) * 640 + x + x0)];
    }
    for (const int tile : {4, 5, 8, 32}) {
      for (const int mode : {0, 1, 2, 3}) {
        const bool smooth = mode != 0;
        DetectorParams p;
        p.tile_size_px = tile;
        p.smooth_before_threshold = smooth;
        p.raw_binarize_contrast = mode == 1 ? 256 : mode == 2 ? 128 : 1;
        WorkCounter work;
        adaptive_threshold(p, *ws, ImageView<const Gray8>(crop.data(), w, h), work);
        const std::vector<std::uint8_t> expected = reference_dark(p, crop, w, h);
        int differ = 0, dark = 0;
        for (std::size_t i = 0; i < expected.size(); ++i) {
          differ += ws->dark[i] != expected[i];
          dark += expected[i];
        }
        EXPECT_EQ(differ, 0) << w << "x" << h << " tile " << tile << " mode " << mode;
        EXPECT_GT(dark, w > 32 ? 500 : 0) << w << "x" << h << " tile " << tile;
      }
    }
  }
}

// The runs of the mask (packed 64 pixels a word) are the dark stretches of each row, for widths with and without a
// partial last word, random masks and rows ending dark; each run's component root is the smallest run of its
// 8-connected component.
TEST_F(DetectorTest, RunsEqualThePlainScanOfTheMask) {
  std::uint32_t lcg = 7;
  for (const int w : {16, 63, 64, 65, 203, 640}) {
    const int h = 37, stride = w + 2;
    std::memset(ws->dark, 0, static_cast<std::size_t>(stride) * (h + 2));
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        lcg = lcg * 1664525U + 1013904223U;
        ws->dark[static_cast<std::size_t>((y + 1) * stride + x + 1)] = (lcg >> 28) < (y % 3 == 0 ? 12U : 6U);
      }
    }
    WorkCounter work;
    (void)segment_components(DetectorParams{}, *ws, w, h, work);
    std::int32_t n = 0;
    int mismatched = 0;
    for (int y = 0; y < h; ++y) {
      EXPECT_EQ(ws->row_first_run[y], n) << w;
      const std::uint8_t* row = ws->dark + static_cast<std::ptrdiff_t>(y + 1) * stride + 1;
      for (int x = 0; x < w;) {
        if (row[x] == 0) {
          ++x;
          continue;
        }
        int x1 = x;
        while (x1 + 1 < w && row[x1 + 1] != 0) ++x1;
        mismatched += n >= ws->run_count || ws->run_x0[n] != x || ws->run_x1[n] != x1 || ws->run_y[n] != y;
        ++n;
        x = x1 + 1;
      }
    }
    EXPECT_EQ(ws->run_count, n) << w;
    EXPECT_EQ(mismatched, 0) << w;
    EXPECT_GT(n, 3 * h) << w;
    // Components: every run labelled with the smallest run of its 8-connected component, by relaxation.
    std::vector<std::int32_t> label(static_cast<std::size_t>(n));
    for (std::int32_t i = 0; i < n; ++i) label[static_cast<std::size_t>(i)] = i;
    for (bool changed = true; changed;) {
      changed = false;
      for (std::int32_t i = 0; i < n; ++i) {
        const int y = ws->run_y[i];
        for (std::int32_t k = y > 0 ? ws->row_first_run[y - 1] : 0; y > 0 && k < ws->row_first_run[y]; ++k) {
          if (ws->run_x0[k] > ws->run_x1[i] + 1 || ws->run_x1[k] + 1 < ws->run_x0[i]) {
            continue;
          }
          std::int32_t& a = label[static_cast<std::size_t>(i)];
          std::int32_t& b = label[static_cast<std::size_t>(k)];
          if (a != b) a = b = std::min(a, b), changed = true;
        }
      }
    }
    int relabelled = 0, merged = 0;
    for (std::int32_t i = 0; i < n; ++i) {
      relabelled += ws->parent[i] != label[static_cast<std::size_t>(i)];
      merged += label[static_cast<std::size_t>(i)] != i;
    }
    EXPECT_EQ(relabelled, 0) << w;
    EXPECT_GT(merged, n / 4) << w;
  }
}

TEST(SyntheticTest, RenderingIsDeterministicAndChecksTheFrame) {
  const MarkerFamily& f = *find_family("tag25h9");
  auto synth = std::make_unique<SyntheticWorkspace>();
  SyntheticScene scene;
  make_scene(SceneSet::kHard, f, 5, &scene);
  std::vector<Gray8> a(640 * 480), b(640 * 480);
  SyntheticTruth ta, tb;
  {
    heap_guard::Scope guard;
    ASSERT_TRUE(render_synthetic(scene, *synth, ImageView<Gray8>(a.data(), 640, 480), &ta).is_ok());
    EXPECT_EQ(guard.allocations(), 0U);
  }
  ASSERT_TRUE(render_synthetic(scene, *synth, ImageView<Gray8>(b.data(), 640, 480), &tb).is_ok());
  EXPECT_EQ(a, b);
  ASSERT_EQ(ta.size(), scene.markers.size());
  for (std::size_t i = 0; i < ta.size(); ++i) {
    // Corners are the exact projections of the black square.
    const double h = 0.5 * scene.markers[i].side_m;
    const Eigen::Vector2d tl = project(scene.camera, scene.markers[i].T_cam_marker * Eigen::Vector3d(-h, h, 0.0));
    EXPECT_LT((ta[i].corners[0] - tl).norm(), 1e-12);
    EXPECT_GT(ta[i].side_px, 17.0);
    EXPECT_LT(ta[i].side_px, 61.0);
  }
  EXPECT_EQ(render_synthetic(scene, *synth, ImageView<Gray8>(a.data(), 320, 240), nullptr).code(),
            StatusCode::kInvalidArgument);
}

// The same pixels on every platform: a hash of the first frames of the hard and easy sets, taken on x86-64 and
// checked by this test on aarch64 too (it once failed there: three random draws passed as function arguments
// were taken in another order).
TEST(SyntheticTest, ScenesAndPixelsAreTheSameOnEveryPlatform) {
  const MarkerFamily& f = *find_family("tag36h11");
  auto synth = std::make_unique<SyntheticWorkspace>();
  std::vector<Gray8> pixels(640 * 480);
  std::uint64_t hash = 1469598103934665603ULL;  // FNV-1a
  for (const SceneSet set : {SceneSet::kHard, SceneSet::kEasy}) {
    for (int i = 0; i < 4; ++i) {
      SyntheticScene scene;
      make_scene(set, f, 8000 + i, &scene);
      ASSERT_TRUE(render_synthetic(scene, *synth, ImageView<Gray8>(pixels.data(), 640, 480), nullptr).is_ok());
      for (const Gray8 v : pixels) hash = (hash ^ v) * 1099511628211ULL;
    }
  }
  EXPECT_EQ(hash, 0xd934a4f2a8b38ed3ULL) << std::hex << hash;
}

// One marker square to the pixel grid, no clutter, its centre `phase` eighths of a pixel right of and below (320, 240).
SyntheticScene axis_aligned_scene(const MarkerFamily& family, int phase, double side_px) {
  SyntheticScene scene;
  scene.family = &family;
  scene.clutter_shapes = 0;
  SyntheticMarker m;
  m.id = 7;
  m.T_cam_marker =
      marker_pose_for_pixel(scene.camera, 320.0 + phase / 8.0, 240.0 + phase / 8.0, side_px, 0.05, 0.0, 0.0, 0.0);
  (void)scene.markers.push_back(m);
  return scene;
}

// A marker whose edges run along the pixel axes, moved in eighths of a pixel: the drawn top edge of its black square
// (from the grey levels down every column across it, including the columns where a cell boundary meets it) is where
// the marker is, at every phase. A 4 x 4 supersample put it up to 1/8 px off, and every detector was scored
// against that.
TEST(SyntheticTest, EdgesParallelToThePixelAxesAreDrawnAtTheirSubPixelPlace) {
  const MarkerFamily& f = *find_family("tag36h11");
  auto synth = std::make_unique<SyntheticWorkspace>();
  std::vector<Gray8> pixels(640 * 480);
  ImageView<Gray8> frame(pixels.data(), 640, 480);
  double worst = 0.0;
  int columns = 0;
  for (int phase = 0; phase < 8; ++phase) {
    const SyntheticScene scene = axis_aligned_scene(f, phase, 80.0);
    SyntheticTruth truth;
    ASSERT_TRUE(render_synthetic(scene, *synth, frame, &truth).is_ok());
    const Eigen::Vector2d tl = truth[0].corners[0], tr = truth[0].corners[1];
    const int a = static_cast<int>(std::floor(tl.y())) - 3, b = a + 6;  // white quiet zone .. black border
    for (int x = static_cast<int>(tl.x()) + 2; x <= static_cast<int>(tr.x()) - 2; ++x, ++columns) {
      const double white = frame.at(x, a), black = frame.at(x, b);
      ASSERT_GT(white - black, 150.0);
      double edge = a - 0.5;
      for (int y = a; y <= b; ++y) edge += (frame.at(x, y) - black) / (white - black);
      worst = std::max(worst, std::abs(edge - tl.y()));
    }
  }
  EXPECT_GT(columns, 8 * 70);
  EXPECT_LT(worst, 0.01);
}

// The detector's corners do not depend on where an edge parallel to a pixel axis falls between pixel centres
// (a mid-level crossing alone is off by up to ~0.035 px with the phase, and on such a side every point shares it:
// 0.079 px at the worst corner here, against 0.016 with the area estimate).
TEST_F(DetectorTest, CornersOfAxisAlignedMarkersDoNotDependOnTheSubPixelPhase) {
  double worst = 0.0;
  for (int phase = 0; phase < 8; ++phase) {
    SyntheticScene scene = axis_aligned_scene(*family, phase, 60.0);
    scene.blur_sigma_px = 0.6;
    render(scene);
    const Detections& d = detect(*detector, *ws, frame());
    ASSERT_EQ(d.markers.size(), 1U) << phase;
    for (int k = 0; k < 4; ++k) worst = std::max(worst, (d.markers[0].corners[k] - truth[0].corners[k]).norm());
  }
  EXPECT_LT(worst, 0.025);
}

}  // namespace
}  // namespace arkin::vision
