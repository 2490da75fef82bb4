// Code tables and decoding: every code of every family, 4 rotations, bit-error correction limits, and the
// whole pipeline on rendered markers.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <memory>
#include <vector>

#include "vision/decode.hpp"
#include "vision/detector.hpp"
#include "vision/synthetic.hpp"

namespace arkin::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<const MarkerFamily*> all_families() {
  std::vector<const MarkerFamily*> out;
  out.reserve(static_cast<std::size_t>(kGeneratedFamilyCount));
  for (int i = 0; i < kGeneratedFamilyCount; ++i) out.push_back(&kGeneratedFamilies[i]);
  return out;
}

TEST(VisionCodes, FamiliesHaveTheDocumentedSizesAndDistances) {
  struct Expect {
    const char* name;
    int bits, count, min_distance;
  } expected[] = {{"tag36h11", 6, 587, 11},
                  {"tag25h9", 5, 35, 9},
                  {"aruco_4x4_50", 4, 50, 4},
                  {"aruco_5x5_100", 5, 100, 7},
                  {"aruco_6x6_250", 6, 250, 11}};
  for (const Expect& e : expected) {
    const MarkerFamily* f = find_family(e.name);
    ASSERT_NE(f, nullptr) << e.name;
    EXPECT_EQ(f->bits_per_side, e.bits) << e.name;
    EXPECT_EQ(f->code_count, e.count) << e.name;
    EXPECT_EQ(f->min_distance, e.min_distance) << e.name;
  }
  EXPECT_EQ(find_family("no_such_family"), nullptr);
}

TEST(VisionCodes, RotationIsAQuarterTurn) {
  // 3x3 grid with only the top-left cell white: a clockwise quarter turn moves it to the top-right.
  const std::uint64_t top_left = 1ULL << 8, top_right = 1ULL << 6;
  EXPECT_EQ(rotate_code_clockwise(top_left, 3), top_right);
  for (const MarkerFamily* f : all_families()) {
    for (int id = 0; id < f->code_count; ++id) {
      std::uint64_t c = f->codes[id];
      for (int k = 0; k < 4; ++k) c = rotate_code_clockwise(c, f->bits_per_side);
      ASSERT_EQ(c, f->codes[id]) << f->name << " id " << id;
    }
  }
}

TEST(VisionCodes, EveryCodeDecodesAtFourRotations) {
  for (const MarkerFamily* f : all_families()) {
    auto detector = std::make_unique<Detector>();
    ASSERT_TRUE(make_detector(*f, DetectorParams{}, detector.get()).is_ok());
    for (int id = 0; id < f->code_count; ++id) {
      std::uint64_t c = f->codes[id];
      for (int k = 0; k < 4; ++k) {
        int got_id, rotation, hamming;
        ASSERT_TRUE(decode_bits(*detector, c, &got_id, &rotation, &hamming)) << f->name << " id " << id;
        EXPECT_EQ(got_id, id);
        EXPECT_EQ(rotation, k);
        EXPECT_EQ(hamming, 0);
        c = rotate_code_clockwise(c, f->bits_per_side);
      }
    }
  }
}

// Flips `count` distinct bits chosen by a fixed LCG.
std::uint64_t flip_bits(std::uint64_t code, int nbits, int count, std::uint32_t& seed) {
  std::uint64_t mask = 0;
  while (std::popcount(mask) < count) {
    seed = seed * 1664525U + 1013904223U;
    mask |= 1ULL << ((seed >> 8) % static_cast<std::uint32_t>(nbits));
  }
  return code ^ mask;
}

TEST(VisionCodes, CorrectsUpToTheGuaranteedDistanceAndNoFurther) {
  for (const MarkerFamily* f : all_families()) {
    DetectorParams params;
    params.max_correction_bits = 64;  // clamped to the family's guarantee
    auto detector = std::make_unique<Detector>();
    ASSERT_TRUE(make_detector(*f, params, detector.get()).is_ok());
    const int t = f->guaranteed_correction();
    ASSERT_EQ(detector->correction_bits, t) << f->name;
    const int nbits = f->bits_per_side * f->bits_per_side;
    std::uint32_t seed = 12345;
    int rejected_beyond = 0;
    for (int id = 0; id < f->code_count; ++id) {
      for (int errors = 1; errors <= t; ++errors) {
        const std::uint64_t word = flip_bits(f->codes[id], nbits, errors, seed);
        int got_id, rotation, hamming;
        ASSERT_TRUE(decode_bits(*detector, word, &got_id, &rotation, &hamming)) << f->name << " " << errors;
        EXPECT_EQ(got_id, id);
        EXPECT_EQ(rotation, 0);
        EXPECT_EQ(hamming, errors);
      }
      // t + 1 errors: never accepted as the original id; rejected unless another code happens to lie within t.
      const std::uint64_t word = flip_bits(f->codes[id], nbits, t + 1, seed);
      int nearest = 65;
      for (int other = 0; other < f->code_count; ++other) {
        std::uint64_t c = f->codes[other];
        for (int k = 0; k < 4; ++k, c = rotate_code_clockwise(c, f->bits_per_side)) {
          nearest = std::min(nearest, std::popcount(word ^ c));
        }
      }
      int got_id, rotation, hamming;
      const bool accepted = decode_bits(*detector, word, &got_id, &rotation, &hamming);
      if (nearest > t) {
        EXPECT_FALSE(accepted) << f->name << " id " << id;
        ++rejected_beyond;
      } else if (accepted) {
        EXPECT_NE(got_id, id);
        EXPECT_LE(hamming, t);
      }
    }
    EXPECT_GT(rejected_beyond, f->code_count / 2) << f->name;  // the typical case is a rejection
  }
}

TEST(VisionCodes, DefaultCorrectionIsTwoBitsAtMostAndNoneFor4x4) {
  auto detector = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*find_family("tag36h11"), DetectorParams{}, detector.get()).is_ok());
  EXPECT_EQ(detector->correction_bits, 2);
  ASSERT_TRUE(make_detector(*find_family("tag25h9"), DetectorParams{}, detector.get()).is_ok());
  EXPECT_EQ(detector->correction_bits, 2);
  // 16 bits at distance 4: one corrected bit makes text read as a code, so none unless asked.
  ASSERT_TRUE(make_detector(*find_family("aruco_4x4_50"), DetectorParams{}, detector.get()).is_ok());
  EXPECT_EQ(detector->correction_bits, 0);
  DetectorParams asked;
  asked.max_correction_bits = 2;
  ASSERT_TRUE(make_detector(*find_family("aruco_4x4_50"), asked, detector.get()).is_ok());
  EXPECT_EQ(detector->correction_bits, 1);  // min distance 4 guarantees only 1
  asked.max_correction_bits = -2;
  EXPECT_EQ(make_detector(*find_family("aruco_4x4_50"), asked, detector.get()).code(), StatusCode::kInvalidArgument);
}

// A grid of upright-or-turned markers, fronto-parallel, on plain texture.
struct Sheet {
  SyntheticScene scene;
  SyntheticTruth truth;
};

void layout(const MarkerFamily& f, int first_id, int quarter_turns, Sheet* sheet) {
  sheet->scene = SyntheticScene{};
  sheet->scene.family = &f;
  sheet->scene.clutter_shapes = 0;
  sheet->scene.blur_sigma_px = 0.6;
  sheet->scene.seed = static_cast<std::uint64_t>(first_id * 4 + quarter_turns + 1);
  const double side_px = 6.0 * f.cells_per_side();  // 6 px per cell
  const int columns = 640 / 80, rows = 480 / 80;
  for (int k = 0; k < columns * rows && first_id + k < f.code_count; ++k) {
    SyntheticMarker m;
    m.id = first_id + k;
    const int row = k / columns, column = k % columns;
    const double u = 40.0 + 80.0 * column, v = 40.0 + 80.0 * row;
    m.T_cam_marker = marker_pose_for_pixel(sheet->scene.camera, u, v, std::min(side_px, 48.0), 0.05,
                                           quarter_turns * 0.5 * kPi, 0.0, 0.0);
    ASSERT_TRUE(sheet->scene.markers.push_back(m));
  }
}

TEST(VisionCodes, EveryRenderedCodeDecodesAtFourRotationsWithCorners) {
  auto synth = std::make_unique<SyntheticWorkspace>();
  auto ws = std::make_unique<DetectorWorkspace>();
  auto detector = std::make_unique<Detector>();
  std::vector<Gray8> pixels(640 * 480);
  ImageView<Gray8> frame(pixels.data(), 640, 480);
  for (const MarkerFamily* f : all_families()) {
    ASSERT_TRUE(make_detector(*f, DetectorParams{}, detector.get()).is_ok());
    for (int turns = 0; turns < 4; ++turns) {
      for (int first = 0; first < f->code_count; first += 48) {
        Sheet sheet;
        layout(*f, first, turns, &sheet);
        ASSERT_TRUE(render_synthetic(sheet.scene, *synth, frame, &sheet.truth).is_ok());
        const Detections& d = detect(*detector, *ws, frame);
        ASSERT_TRUE(d.status.is_ok()) << d.status.message();
        ASSERT_EQ(d.markers.size(), sheet.truth.size()) << f->name << " first " << first << " turns " << turns;
        for (const MarkerTruth& t : sheet.truth) {
          bool found = false;
          for (const Detection& m : d.markers) {
            if (m.id != t.id) continue;
            found = true;
            EXPECT_EQ(m.hamming, 0);
            for (int j = 0; j < 4; ++j) {
              EXPECT_LT((m.corners[j] - t.corners[j]).norm(), 0.25) << f->name << " id " << t.id << " corner " << j;
            }
          }
          EXPECT_TRUE(found) << f->name << " id " << t.id << " turns " << turns;
        }
      }
    }
  }
}

TEST(VisionCodes, RenderedBitErrorsAreCorrectedWithinTheLimit) {
  const MarkerFamily& f = *find_family("tag36h11");
  auto synth = std::make_unique<SyntheticWorkspace>();
  auto ws = std::make_unique<DetectorWorkspace>();
  auto detector = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(f, DetectorParams{}, detector.get()).is_ok());  // corrects 2
  std::vector<Gray8> pixels(640 * 480);
  ImageView<Gray8> frame(pixels.data(), 640, 480);
  std::uint32_t seed = 99;
  for (int errors = 0; errors <= 4; ++errors) {
    SyntheticScene scene;
    scene.family = &f;
    scene.clutter_shapes = 0;
    for (int k = 0; k < 6; ++k) {
      SyntheticMarker m;
      m.id = 100 + 37 * k;
      const int row = k / 3, column = k % 3;
      m.T_cam_marker = marker_pose_for_pixel(scene.camera, 110.0 + 200.0 * column, 130.0 + 220.0 * row, 80.0, 0.05,
                                             0.3 * k, 0.2, 1.0 * k);
      m.flipped_bits = flip_bits(0, 36, errors, seed);
      ASSERT_TRUE(scene.markers.push_back(m));
    }
    ASSERT_TRUE(render_synthetic(scene, *synth, frame, nullptr).is_ok());
    const Detections& d = detect(*detector, *ws, frame);
    if (errors <= 2) {
      ASSERT_EQ(d.markers.size(), 6U) << errors;
      for (const Detection& m : d.markers) EXPECT_EQ(m.hamming, errors);
    } else {
      for (const Detection& m : d.markers) ADD_FAILURE() << "id " << m.id << " decoded with " << errors << " errors";
    }
  }
}

}  // namespace
}  // namespace arkin::vision
