// What real photographs do to the detector, on frames the project makes: printed text and clutter that look like
// small squares (no marker may be read from them), tags touching the frame's edge, tags seen at steep angles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "render/bitmap_font.hpp"
#include "tests/vision/photo_scenes.hpp"
#include "vision/detector.hpp"
#include "vision/synthetic.hpp"

namespace arkin::vision {
namespace {

struct Lcg {
  std::uint32_t state;
  std::uint32_t next() {
    state = state * 1664525U + 1013904223U;
    return state >> 8;
  }
  double uniform() { return static_cast<double>(next() & 0xFFFFFF) / 16777216.0; }
};

// A printed page photographed: lines of random printable characters (the built-in 5x7 font, `px_per_dot` pixels
// per font dot, antialiased by 4 x 4 supersampling), dark ink on paper, a light blur and sensor noise.
void draw_text_page(std::vector<Gray8>& pixels, int w, int h, double px_per_dot, std::uint32_t seed) {
  Lcg rng{seed};
  const int paper = 190 + static_cast<int>(rng.next() % 50), ink = 15 + static_cast<int>(rng.next() % 50);
  std::vector<float> cover(static_cast<std::size_t>(w) * h, 0.0f);
  const double advance = render::kGlyphAdvance * px_per_dot, line = render::kLineAdvance * px_per_dot * 1.2;
  for (double y0 = 4.0; y0 + render::kGlyphHeight * px_per_dot < h - 4; y0 += line) {
    for (double x0 = 4.0; x0 + advance < w - 4; x0 += advance) {
      const std::uint32_t r = rng.next();
      if (r % 7 == 0) continue;  // a space
      const char c = static_cast<char>(33 + (r >> 4) % 94);
      const render::Glyph& g = render::glyph(c);
      const int x_end = std::min(w, static_cast<int>(x0 + advance) + 1);
      const int y_end = std::min(h, static_cast<int>(y0 + render::kGlyphHeight * px_per_dot) + 1);
      for (int y = static_cast<int>(y0); y < y_end; ++y) {
        for (int x = static_cast<int>(x0); x < x_end; ++x) {
          int hits = 0;
          for (int sy = 0; sy < 4; ++sy) {
            for (int sx = 0; sx < 4; ++sx) {
              const int col = static_cast<int>(std::floor((x + (sx + 0.5) / 4.0 - 0.5 - x0) / px_per_dot));
              const int row = static_cast<int>(std::floor((y + (sy + 0.5) / 4.0 - 0.5 - y0) / px_per_dot));
              if (col < 0 || row < 0 || col >= render::kGlyphWidth || row >= render::kGlyphHeight) continue;
              hits += (g[static_cast<std::size_t>(row)] >> (render::kGlyphWidth - 1 - col)) & 1U;
            }
          }
          cover[static_cast<std::size_t>(y) * w + x] =
              std::max(cover[static_cast<std::size_t>(y) * w + x], hits / 16.0f);
        }
      }
    }
  }
  pixels.assign(static_cast<std::size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      // [1 2 1]^2 / 16 blur of the coverage, then noise of sigma ~4 grey levels.
      double sum = 0.0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
          sum += (2 - std::abs(dx)) * (2 - std::abs(dy)) * cover[static_cast<std::size_t>(yy) * w + xx];
        }
      }
      const double noise = 4.0 * (rng.uniform() + rng.uniform() + rng.uniform() - 1.5) * 2.0;
      const double v = paper + (ink - paper) * sum / 16.0 + noise;
      pixels[static_cast<std::size_t>(y) * w + x] = static_cast<Gray8>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
}

TEST(PhotoConditions, PrintedTextReadsAsNoMarkerOfAnyFamily) {
  constexpr int kW = 640, kH = 480;
  auto ws = std::make_unique<DetectorWorkspace>(kW, kH);
  std::vector<Gray8> pixels;
  int frames = 0;
  for (int f = 0; f < kGeneratedFamilyCount; ++f) {
    const MarkerFamily& family = kGeneratedFamilies[f];
    auto detector = std::make_unique<Detector>();
    ASSERT_TRUE(make_detector(family, DetectorParams{}, detector.get()).is_ok());
    int false_positives = 0, quads = 0;
    for (int page = 0; page < 24; ++page) {
      const double px_per_dot = 1.6 + 0.2 * (page % 6);  // glyphs 8..14 px wide, 11..20 px tall
      draw_text_page(pixels, kW, kH, px_per_dot, 1000U + static_cast<std::uint32_t>(page));
      const Detections& d = detect(*detector, *ws, ImageView<const Gray8>(pixels.data(), kW, kH));
      EXPECT_TRUE(d.status.is_ok()) << d.status.message();
      false_positives += static_cast<int>(d.markers.size());
      quads += static_cast<int>(d.work.quads);
      ++frames;
    }
    EXPECT_EQ(false_positives, 0) << family.name << " on " << quads << " quads";
    EXPECT_GT(quads, 0) << family.name << ": the pages must offer quads to reject";
  }
  EXPECT_EQ(frames, 24 * kGeneratedFamilyCount);
}

// Markers whose black square ends `gap` px from a border of the frame (its quiet zone cut by the frame), on
// each of the four borders.
struct EdgeCase {
  int gap;
  int border;  // 0 left, 1 top, 2 right, 3 bottom
};

TEST(PhotoConditions, MarkersTouchingTheFrameEdgeAreFound) {
  constexpr int kW = 640, kH = 480;
  const MarkerFamily& family = *find_family("tag36h11");
  auto detector = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(family, DetectorParams{}, detector.get()).is_ok());
  auto ws = std::make_unique<DetectorWorkspace>(kW, kH);
  auto synth = std::make_unique<SyntheticWorkspace>();
  std::vector<Gray8> pixels(kW * kH);
  ImageView<Gray8> frame(pixels.data(), kW, kH);
  int found = 0, cases = 0, wrong = 0;
  for (int gap : {0, 1, 2, 4}) {
    for (int border = 0; border < 4; ++border) {
      for (double side : {40.0, 80.0}) {
        SyntheticScene scene;
        scene.family = &family;
        scene.clutter_shapes = 10;
        scene.blur_sigma_px = 0.7;
        scene.noise_sigma = 2.0;
        scene.seed = static_cast<std::uint64_t>(100 + gap * 8 + border * 2 + (side > 50 ? 1 : 0));
        const double h = 0.5 * side + gap;
        const double u = border == 0 ? h : border == 2 ? kW - 1 - h : 0.5 * kW;
        const double v = border == 1 ? h : border == 3 ? kH - 1 - h : 0.5 * kH;
        SyntheticMarker m;
        m.id = 7 + border;
        m.T_cam_marker = marker_pose_for_pixel(scene.camera, u, v, side, 0.05, 0.0, 0.0, 0.0);
        ASSERT_TRUE(scene.markers.push_back(m));
        SyntheticTruth truth;
        ASSERT_TRUE(render_synthetic(scene, *synth, frame, &truth).is_ok());
        const Detections& d = detect(*detector, *ws, frame);
        ++cases;
        bool hit = false;
        double worst = 0.0;
        for (const Detection& det : d.markers) {
          if (det.id != m.id) {
            ++wrong;
            continue;
          }
          double e = 0.0;
          for (int j = 0; j < 4; ++j) e = std::max(e, (det.corners[j] - truth[0].corners[j]).norm());
          // A side on the frame's edge keeps its traced place (documented: within 1 px).
          hit = hit || e < (gap == 0 ? 1.0 : 0.3);
          worst = e;
        }
        found += hit ? 1 : 0;
        EXPECT_TRUE(hit) << "gap " << gap << " border " << border << " side " << side << ": " << d.markers.size()
                         << " markers (corner error " << worst << " px), rejected border " << d.rejected.frame_border
                         << " refine " << d.rejected.refine << " decode border " << d.rejected.border;
      }
    }
  }
  EXPECT_EQ(found, cases);
  EXPECT_EQ(wrong, 0);
}

// Markers seen at 60..80 degrees from the frame's normal (a sheet on a table photographed from the side): their
// bounding boxes reach 6:1 and more, opposite sides differ by the perspective.
int steep_view_hits(const Detector& detector, DetectorWorkspace& ws, SyntheticWorkspace& synth, double tilt_deg,
                    int* cases, double* worst_corner_px) {
  constexpr int kW = 1280, kH = 720;
  std::vector<Gray8> pixels(kW * kH);
  ImageView<Gray8> frame(pixels.data(), kW, kH);
  int hits = 0;
  for (int k = 0; k < 8; ++k) {
    SyntheticScene scene;
    scene.family = detector.family;
    scene.camera.width = kW;
    scene.camera.height = kH;
    scene.camera.fx = scene.camera.fy = 1000.0;
    scene.camera.cx = 639.5;
    scene.camera.cy = 359.5;
    scene.clutter_shapes = 20;
    scene.blur_sigma_px = 0.8;
    scene.noise_sigma = 3.0;
    scene.seed = static_cast<std::uint64_t>(300 + k + 10 * static_cast<int>(tilt_deg));
    for (int j = 0; j < 3; ++j) {
      SyntheticMarker m;
      m.id = 20 + 3 * k + j;
      const double axis = (k * 45.0 + j * 15.0) * 3.14159265358979 / 180.0;
      m.T_cam_marker = marker_pose_for_pixel(scene.camera, 240.0 + 400.0 * j, 360.0, 150.0 + 30.0 * j, 0.05, 0.4 * k,
                                             tilt_deg * 3.14159265358979 / 180.0, axis);
      (void)scene.markers.push_back(m);
    }
    SyntheticTruth truth;
    EXPECT_TRUE(render_synthetic(scene, synth, frame, &truth).is_ok());
    const Detections& d = detect(detector, ws, frame);
    for (const MarkerTruth& t : truth) {
      if (!t.in_frame) continue;
      ++*cases;
      for (const Detection& det : d.markers) {
        if (det.id != t.id) continue;
        double e = 0.0;
        for (int c = 0; c < 4; ++c) e = std::max(e, (det.corners[c] - t.corners[c]).norm());
        if (e > 3.0) continue;
        *worst_corner_px = std::max(*worst_corner_px, e);
        ++hits;
        break;
      }
    }
  }
  return hits;
}

TEST(PhotoConditions, MarkersSeenAtSixtyToEightyDegreesAreFound) {
  const MarkerFamily& family = *find_family("tag36h11");
  auto detector = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(family, DetectorParams{}, detector.get()).is_ok());
  auto ws = std::make_unique<DetectorWorkspace>(1280, 720);
  auto synth = std::make_unique<SyntheticWorkspace>();
  // Floors as measured on these frames (hits of 24 / 22 / 19 / 18 markers in the frame: 23, 18, 18, 16): under the
  // 4:1 box and side rule with refinement all or nothing it was 22, 18, 13 and 6; with quad angles down to 20 deg
  // (sin 0.34) instead of 15, 80 deg was 11.
  struct Floor {
    double tilt_deg, recall, worst_corner_px;
  } floors[] = {{60.0, 0.90, 2.0}, {70.0, 0.80, 1.0}, {75.0, 0.90, 1.5}, {80.0, 0.80, 2.5}};
  for (const Floor& f : floors) {
    int cases = 0;
    double worst = 0.0;
    const int hits = steep_view_hits(*detector, *ws, *synth, f.tilt_deg, &cases, &worst);
    ASSERT_GT(cases, 15);
    std::printf("%.0f deg: %d of %d, worst corner %.2f px\n", f.tilt_deg, hits, cases, worst);
    EXPECT_GE(hits, f.recall * cases) << f.tilt_deg << " deg: " << hits << " of " << cases;
    EXPECT_LE(worst, f.worst_corner_px) << f.tilt_deg << " deg";
  }
}

// Recall, false positives and corner error per photograph condition (photo_scenes.hpp), 30 frames each.
struct ConditionScore {
  int truths = 0, matched = 0, false_positives = 0;
  double worst_corner_px = 0.0;
};

ConditionScore score_condition(photo::Condition c, const Detector& detector, DetectorWorkspace& ws,
                               SyntheticWorkspace& synth, int frames) {
  ConditionScore score;
  std::vector<Gray8> pixels(limits::kMaxFramePixels);
  for (int i = 0; i < photo::frame_count(c, frames); ++i) {
    SyntheticScene scene;
    photo::make_photo_scene(c, *detector.family, i, &scene);
    ImageView<Gray8> frame(pixels.data(), scene.camera.width, scene.camera.height);
    SyntheticTruth truth;
    EXPECT_TRUE(render_synthetic(scene, synth, frame, &truth).is_ok());
    const Detections& d = detect(detector, ws, frame);
    for (const Detection& det : d.markers) {
      bool matched = false;
      for (const MarkerTruth& t : truth) {
        if (t.id != det.id) continue;
        double e = 0.0;
        for (int j = 0; j < 4; ++j) e = std::max(e, (det.corners[j] - t.corners[j]).norm());
        if (e > 0.25 * t.side_px) continue;
        matched = true;
        if (t.in_frame) {
          ++score.matched;
          score.worst_corner_px = std::max(score.worst_corner_px, e);
        }
      }
      score.false_positives += matched ? 0 : 1;
    }
    for (const MarkerTruth& t : truth) score.truths += t.in_frame ? 1 : 0;
  }
  return score;
}

TEST(PhotoConditions, EachConditionKeepsItsRecallFloorWithoutFalsePositives) {
  const MarkerFamily& family = *find_family("tag36h11");
  auto detector = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(family, DetectorParams{}, detector.get()).is_ok());
  auto ws = std::make_unique<DetectorWorkspace>(1920, 1080);
  auto synth = std::make_unique<SyntheticWorkspace>();
  // Floors as measured on x86-64 (30 frames per condition; recall of the tags whose quiet zone is in the frame) and
  // the worst corner error of a found tag. Cut by the frame: no tag is wholly inside, nothing may be misread.
  // Whether a tag at the frame's edge counts as in view flips with the platform's libm (aarch64 under qemu: defocus
  // 87 tags in view instead of 86, uneven light 89 instead of 90), so the tags in view may differ by 2 and the floor
  // is a number of misses: one more than measured. The steep sheet (10 frames of 80 tags) and the tags of 12-20 px
  // differ more between the platforms (x86-64: 769 of 778 found, worst corner 2.00 px, and 149 of 180; aarch64
  // under qemu: 761 of 776, 3.43 px, and 142 of 180): their floors are the larger miss count plus one.
  struct Floor {
    photo::Condition condition;
    int max_missed, truths;
    double worst_corner_px;
  } floors[] = {{photo::Condition::kDefocus, 1, 86, 0.4},   {photo::Condition::kMotion, 3, 90, 1.2},
                {photo::Condition::kJpeg, 1, 90, 0.25},     {photo::Condition::kUnevenLight, 1, 90, 0.35},
                {photo::Condition::kDarkNoise, 1, 89, 0.3}, {photo::Condition::kSmallTags, 3, 180, 1.1},
                {photo::Condition::kCutByFrame, 0, 0, 0.0}, {photo::Condition::kSteepSheet, 16, 778, 3.5},
                {photo::Condition::kTinyTags, 39, 180, 1.0}};
  for (const Floor& f : floors) {
    const ConditionScore s = score_condition(f.condition, *detector, *ws, *synth, 30);
    std::printf("%-12s %d of %d, false positives %d, worst corner %.2f px\n", photo::name(f.condition), s.matched,
                s.truths, s.false_positives, s.worst_corner_px);
    EXPECT_LE(std::abs(s.truths - f.truths), f.truths == 0 ? 0 : 2) << photo::name(f.condition);
    EXPECT_LE(s.truths - s.matched, f.max_missed)
        << photo::name(f.condition) << ": " << s.matched << " of " << s.truths;
    EXPECT_EQ(s.false_positives, 0) << photo::name(f.condition);
    EXPECT_LE(s.worst_corner_px, f.worst_corner_px) << photo::name(f.condition);
  }
}

}  // namespace
}  // namespace arkin::vision
