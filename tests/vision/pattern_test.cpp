// ARToolKit-style pattern markers: the .patt reader and writer (layout, orientations, errors), the shipped
// patterns, and detection on synthetic frames with ground truth (right pattern, right orientation, corners,
// no false positives, no heap).
#include "vision/pattern.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "base/heap_guard.hpp"
#include "vision/detector.hpp"
#include "vision/pattern_file.hpp"
#include "vision/synthetic.hpp"

namespace arkin::vision {
namespace {

constexpr int kSide = limits::kPatternSide;

// A grid with no symmetry: a gradient plus a bright off-centre block.
PatternGrid asymmetric_grid(int seed) {
  PatternGrid g{};
  for (int r = 0; r < kSide; ++r) {
    for (int c = 0; c < kSide; ++c) {
      int v = (r * 11 + c * 3 + seed * 37) % 200;
      if (r >= 2 && r < 6 && c >= 9 + seed % 3 && c < 13 + seed % 3) v = 255;
      g[static_cast<std::size_t>(r * kSide + c)] = static_cast<std::uint8_t>(v);
    }
  }
  return g;
}

// Written independently of the library: out(r, c) = in(c, n-1-r), a quarter turn counter-clockwise.
PatternGrid turn_counter_clockwise(const PatternGrid& in, int n = kSide) {
  PatternGrid out{};
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      out[static_cast<std::size_t>(r * n + c)] = in[static_cast<std::size_t>(c * n + (n - 1 - r))];
    }
  }
  return out;
}

// A .patt text from 4 blocks, each written with 3 planes produced by `plane(block, plane, r, c)`.
template <typename Plane>
std::string patt_text(int side, Plane plane) {
  std::string text;
  for (int b = 0; b < 4; ++b) {
    for (int p = 0; p < 3; ++p) {
      for (int r = 0; r < side; ++r) {
        for (int c = 0; c < side; ++c) text += " " + std::to_string(plane(b, p, r, c));
        text += "\n";
      }
    }
    text += "\n";
  }
  return text;
}

TEST(PatternFileTest, FormatThenParseGivesThePatternBackInEveryOrientation) {
  const PatternGrid upright = asymmetric_grid(1);
  auto set = std::make_unique<PatternSet>();
  std::string error;
  ASSERT_TRUE(parse_patt(format_patt(upright), "mem.patt", "mem", set.get(), &error)) << error;
  ASSERT_EQ(set->count(), 1);
  EXPECT_EQ(set->upright(0), upright);
  PatternGrid turned = upright;
  for (int k = 1; k < 4; ++k) {
    turned = rotate_pattern_clockwise(turned);
    EXPECT_EQ(set->view(0, k), turned) << "view " << k;
  }
  EXPECT_STREQ(set->name(0), "mem");
  EXPECT_STREQ(set->family().name, "patt");
  EXPECT_EQ(set->family().code_count, 1);
  EXPECT_EQ(set->family().patterns, set.get());
}

TEST(PatternFileTest, BlockKIsThePatternTurnedKQuarterTurnsCounterClockwise) {
  // ARToolKit writes block k as the pattern turned k times counter-clockwise; the detector's view k is k turns
  // clockwise, so view 1 must come from block 3 and view 3 from block 1. The blocks here are made different
  // (a marker value in one cell) so a swapped mapping shows.
  std::array<PatternGrid, 4> blocks{};
  blocks[0] = asymmetric_grid(2);
  for (std::size_t k = 1; k < 4; ++k) blocks[k] = turn_counter_clockwise(blocks[k - 1]);
  for (std::size_t k = 0; k < 4; ++k) blocks[k][0] = static_cast<std::uint8_t>(10 + k);
  const std::string text = patt_text(kSide, [&](int b, int, int r, int c) {
    return blocks[static_cast<std::size_t>(b)][static_cast<std::size_t>(r * kSide + c)];
  });
  auto set = std::make_unique<PatternSet>();
  std::string error;
  ASSERT_TRUE(parse_patt(text, "blocks.patt", "blocks", set.get(), &error)) << error;
  EXPECT_EQ(set->view(0, 0), blocks[0]);
  EXPECT_EQ(set->view(0, 1), blocks[3]);
  EXPECT_EQ(set->view(0, 2), blocks[2]);
  EXPECT_EQ(set->view(0, 3), blocks[1]);
  // And format_patt writes that layout: block k (every plane) is the upright grid turned k times counter-clockwise.
  const PatternGrid upright = asymmetric_grid(5);
  std::vector<int> numbers;
  const std::string written = format_patt(upright);
  for (std::size_t i = 0; i < written.size();) {
    char* end = nullptr;
    const long v = std::strtol(written.c_str() + i, &end, 10);
    if (end == written.c_str() + i) {
      ++i;
      continue;
    }
    numbers.push_back(static_cast<int>(v));
    i = static_cast<std::size_t>(end - written.c_str());
  }
  ASSERT_EQ(numbers.size(), 4U * 3U * kPatternSamples);
  PatternGrid expected = upright;
  for (int b = 0; b < 4; ++b, expected = turn_counter_clockwise(expected)) {
    for (int p = 0; p < 3; ++p) {
      for (int i = 0; i < kPatternSamples; ++i) {
        ASSERT_EQ(numbers[static_cast<std::size_t>((b * 3 + p) * kPatternSamples + i)],
                  expected[static_cast<std::size_t>(i)])
            << "block " << b << " plane " << p << " sample " << i;
      }
    }
  }
}

TEST(PatternFileTest, ColourPlanesAverageToGreyAndFinerPatternsAverageDown) {
  // Planes 30 / 60 / 90 -> grey 60; a 32 x 32 file whose 2 x 2 blocks hold 0, 100, 100, 200 -> 100.
  const std::string colour =
      patt_text(kSide, [](int, int p, int r, int c) { return (r + c) % 2 == 0 ? 30 * (p + 1) : 255; });
  auto set = std::make_unique<PatternSet>();
  std::string error;
  ASSERT_TRUE(parse_patt(colour, "colour.patt", "colour", set.get(), &error)) << error;
  EXPECT_EQ(set->upright(0)[0], 60);
  EXPECT_EQ(set->upright(0)[1], 255);
  const std::string fine = patt_text(32, [](int, int, int r, int c) {
    if ((c / 2) % 2 == 1) return 255;  // stripes: not the checkerboard above (the set rejects a pattern twice)
    return (r % 2) * 100 + (c % 2) * 100;
  });
  ASSERT_TRUE(parse_patt(fine, "fine.patt", "fine", set.get(), &error)) << error;
  EXPECT_EQ(set->upright(1)[0], 100);
  EXPECT_EQ(set->upright(1)[1], 255);
}

TEST(PatternFileTest, MalformedFilesGiveErrorsWithFileAndLine) {
  auto set = std::make_unique<PatternSet>();
  std::string error;
  std::string text = format_patt(asymmetric_grid(3));
  // Line 5, a token that is not a number.
  std::string bad_token = text;
  std::size_t pos = 0;
  for (int line = 1; line < 5; ++line) pos = bad_token.find('\n', pos) + 1;
  bad_token.replace(pos, 4, " 1x2");
  EXPECT_FALSE(parse_patt(bad_token, "bad.patt", "bad", set.get(), &error));
  EXPECT_NE(error.find("bad.patt:5: '1x2' is not an integer"), std::string::npos) << error;
  std::string big = text;
  big.replace(pos, 4, " 300");
  EXPECT_FALSE(parse_patt(big, "big.patt", "big", set.get(), &error));
  EXPECT_NE(error.find("big.patt:5: value 300 outside 0..255"), std::string::npos) << error;
  EXPECT_FALSE(parse_patt(text.substr(0, text.size() / 2), "short.patt", "short", set.get(), &error));
  EXPECT_NE(error.find("short.patt: 1536 values"), std::string::npos) << error;
  EXPECT_NE(error.find("3072"), std::string::npos) << error;
  EXPECT_FALSE(parse_patt("", "empty.patt", "empty", set.get(), &error));
  EXPECT_NE(error.find("empty.patt: 0 values"), std::string::npos) << error;
  EXPECT_FALSE(parse_patt("-1 " + text, "neg.patt", "neg", set.get(), &error));
  EXPECT_NE(error.find("neg.patt:1: '-1'"), std::string::npos) << error;
  PatternGrid flat{};
  flat.fill(128);
  EXPECT_FALSE(parse_patt(format_patt(flat), "flat.patt", "flat", set.get(), &error));
  EXPECT_NE(error.find("flat.patt: pattern set: a pattern view is flat"), std::string::npos) << error;
  EXPECT_FALSE(load_patt_file("/nonexistent/x.patt", set.get(), &error));
  EXPECT_NE(error.find("/nonexistent/x.patt: no such file"), std::string::npos) << error;
  EXPECT_EQ(set->count(), 0);  // nothing half-added
}

TEST(PatternFileTest, TheSamePictureTwiceIsRefusedAtAnyTurn) {
  // The second could never be matched: the first would win every tie.
  auto set = std::make_unique<PatternSet>();
  const PatternGrid g = asymmetric_grid(6);
  ASSERT_TRUE(set->add_upright(g, "g").is_ok());
  const Status again = set->add_upright(g, "g again");
  EXPECT_EQ(again.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(again.message()).find("same as one already in the set"), std::string::npos);
  EXPECT_EQ(set->add_upright(rotate_pattern_clockwise(g), "g turned").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(set->count(), 1);
  EXPECT_TRUE(set->add_upright(asymmetric_grid(7), "other").is_ok());
}

TEST(PatternFileTest, SetCapacityIsAStatusNotAnOverrun) {
  auto set = std::make_unique<PatternSet>();
  for (int i = 0; i < limits::kMaxPatterns; ++i) ASSERT_TRUE(set->add_upright(asymmetric_grid(i), "p").is_ok());
  const Status full = set->add_upright(asymmetric_grid(99), "one too many");
  EXPECT_EQ(full.code(), StatusCode::kCapacityExceeded);
  EXPECT_EQ(set->count(), limits::kMaxPatterns);
}

TEST(PatternFileTest, FamilySpecsResolveOrExplain) {
  auto set = std::make_unique<PatternSet>();
  std::string error;
  EXPECT_EQ(resolve_family_spec("tag36h11", set.get(), &error), find_family("tag36h11"));
  EXPECT_EQ(resolve_family_spec("tag99", set.get(), &error), nullptr);
  EXPECT_NE(error.find("unknown family 'tag99'"), std::string::npos) << error;
  EXPECT_NE(error.find("patt:FILE"), std::string::npos) << error;
  EXPECT_EQ(resolve_family_spec("patt:", set.get(), &error), nullptr);
  EXPECT_NE(error.find("expected patt:FILE"), std::string::npos) << error;
  EXPECT_EQ(resolve_family_spec("patt:scenes/patterns/a.patt,", set.get(), &error), nullptr);
  auto shipped = std::make_unique<PatternSet>();
  const MarkerFamily* family = resolve_family_spec(
      "patt:scenes/patterns/a.patt,scenes/patterns/r.patt,scenes/patterns/k.patt", shipped.get(), &error);
  ASSERT_NE(family, nullptr) << error;
  EXPECT_EQ(family, &shipped->family());
  EXPECT_EQ(family->code_count, 3);
  EXPECT_STREQ(shipped->name(1), "r");
}

// A picture larger than the grid averages down: a 40 x 40 picture, left half black, right half white.
TEST(PatternFileTest, PicturesAverageDownByArea) {
  std::vector<Gray8> pixels(40 * 40);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 40; ++x) pixels[static_cast<std::size_t>(y * 40 + x)] = x < 20 ? 0 : 255;
  }
  const PatternGrid g = pattern_from_image(ImageView<const Gray8>(pixels.data(), 40, 40));
  EXPECT_EQ(g[0], 0);
  EXPECT_EQ(g[7], 0);  // samples 0..7 cover x < 20
  EXPECT_EQ(g[8], 255);
  EXPECT_EQ(g[15], 255);
}

class PatternDetectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    family = resolve_family_spec("patt:scenes/patterns/a.patt,scenes/patterns/r.patt,scenes/patterns/k.patt",
                                 patterns.get(), &error);
    ASSERT_NE(family, nullptr) << error;
    ASSERT_TRUE(make_detector(*family, DetectorParams{}, detector.get()).is_ok());
  }
  ImageView<Gray8> frame() { return {pixels.data(), 640, 480}; }
  void render(const SyntheticScene& scene) { ASSERT_TRUE(render_synthetic(scene, *synth, frame(), &truth).is_ok()); }

  std::unique_ptr<PatternSet> patterns = std::make_unique<PatternSet>();
  const MarkerFamily* family = nullptr;
  std::unique_ptr<Detector> detector = std::make_unique<Detector>();
  std::unique_ptr<DetectorWorkspace> ws = std::make_unique<DetectorWorkspace>();
  std::unique_ptr<SyntheticWorkspace> synth = std::make_unique<SyntheticWorkspace>();
  std::vector<Gray8> pixels = std::vector<Gray8>(640 * 480);
  SyntheticTruth truth;
};

TEST_F(PatternDetectionTest, ShippedPatternsHaveOneOrientationAndAreTellableApart) {
  for (int a = 0; a < patterns->count(); ++a) {
    for (int b = 0; b < patterns->count(); ++b) {
      for (int k = 0; k < 4; ++k) {
        if (a == b && k == 0) continue;
        const float dot = correlation(patterns->normalised_view(a, 0), patterns->normalised_view(b, k));
        EXPECT_LT(dot, 0.6f) << patterns->name(a) << " vs " << patterns->name(b) << " turned " << k;
      }
    }
  }
}

TEST_F(PatternDetectionTest, EveryPatternAtEveryQuarterTurnIsFoundWithItsCornerOrder) {
  const double kPi = 3.14159265358979323846;
  for (int id = 0; id < patterns->count(); ++id) {
    for (int turn = 0; turn < 4; ++turn) {
      SyntheticScene scene;
      scene.family = family;
      scene.noise_sigma = 2.0;
      scene.blur_sigma_px = 0.6;
      scene.seed = static_cast<std::uint64_t>(100 + 4 * id + turn);
      SyntheticMarker m;
      m.id = id;
      m.T_cam_marker = marker_pose_for_pixel(scene.camera, 300.0 + 20 * turn, 230.0, 110.0, 0.05,
                                             turn * 0.5 * kPi + 0.1, 0.35, 0.7 * turn);
      ASSERT_TRUE(scene.markers.push_back(m));
      render(scene);
      const Detections& d = detect(*detector, *ws, frame());
      ASSERT_EQ(d.markers.size(), 1U) << "pattern " << id << " turn " << turn;
      const Detection& found = d.markers[0];
      EXPECT_EQ(found.id, id) << "turn " << turn;
      EXPECT_GT(found.confidence, 0.9) << "pattern " << id << " turn " << turn;
      EXPECT_GT(found.decision_margin, 0.3) << "pattern " << id << " turn " << turn;
      for (int j = 0; j < 4; ++j) {
        EXPECT_LT((found.corners[j] - truth[0].corners[j]).norm(), 0.5)
            << "pattern " << id << " turn " << turn << " corner " << j;
      }
    }
  }
}

struct SetScore {
  int truths = 0, matched = 0, wrong = 0, stray = 0;
  double corner_sq = 0.0;
  int corners = 0;
};

void score(const SyntheticTruth& truth, const Detections& d, SetScore* s) {
  for (const MarkerTruth& t : truth) {
    if (!t.in_frame) continue;
    ++s->truths;
    for (const Detection& m : d.markers) {
      if ((m.corners[0] - t.corners[0]).norm() > 3.0) continue;
      if (m.id != t.id) {
        ++s->wrong;
        continue;
      }
      ++s->matched;
      for (int j = 0; j < 4; ++j) s->corner_sq += (m.corners[j] - t.corners[j]).squaredNorm();
      s->corners += 4;
    }
  }
  // Anything that is no marker of the scene (markers whose quiet zone leaves the frame count as markers).
  for (const Detection& m : d.markers) {
    bool marker = false;
    for (const MarkerTruth& t : truth) marker = marker || (m.corners[0] - t.corners[0]).norm() <= 3.0;
    s->stray += marker ? 0 : 1;
  }
}

TEST_F(PatternDetectionTest, EasySetFindsEveryPatternMarker) {
  SetScore s;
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
  EXPECT_EQ(s.wrong, 0);
  EXPECT_EQ(s.stray, 0);
  EXPECT_LT(std::sqrt(s.corner_sq / s.corners), 0.08);
}

TEST_F(PatternDetectionTest, HardSetNeverNamesTheWrongPattern) {
  SetScore s;
  for (int i = 0; i < 40; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kHard, *family, 8000 + i, &scene);
    render(scene);
    score(truth, detect(*detector, *ws, frame()), &s);
  }
  EXPECT_GT(s.truths, 60);
  EXPECT_EQ(s.wrong, 0);
  EXPECT_EQ(s.stray, 0);
  // Small soft pattern markers lose their picture before their square: 47 % found here (50 of 106; the same on
  // 150 frames), where tag36h11 keeps 88 %. A floor that catches regressions.
  EXPECT_GE(s.matched, s.truths * 40 / 100) << s.matched << " of " << s.truths;
}

TEST_F(PatternDetectionTest, ClutterAndCodedMarkersAreNotTakenForPatterns) {
  int detections = 0;
  for (int i = 0; i < 150; ++i) {
    SyntheticScene scene;
    make_scene(SceneSet::kEmpty, *family, 9000 + i, &scene);
    render(scene);
    detections += static_cast<int>(detect(*detector, *ws, frame()).markers.size());
  }
  EXPECT_EQ(detections, 0);
  // Coded markers are black squares with a picture too; none may match a pattern.
  const MarkerFamily* codes[] = {find_family("tag36h11"), find_family("aruco_4x4_50"), find_family("aruco_6x6_250")};
  for (const MarkerFamily* coded : codes) {
    for (int i = 0; i < 30; ++i) {
      SyntheticScene scene;
      make_scene(SceneSet::kEasy, *coded, 7100 + i, &scene);
      render(scene);
      const Detections& d = detect(*detector, *ws, frame());
      EXPECT_EQ(d.markers.size(), 0U) << coded->name << " scene " << i;
    }
  }
}

TEST_F(PatternDetectionTest, DetectionUsesNoHeapAndRepeatsBitForBit) {
  SyntheticScene scene;
  make_scene(SceneSet::kEasy, *family, 7003, &scene);
  render(scene);
  ASSERT_TRUE(heap_guard::active());
  Detections first;
  {
    heap_guard::Scope guard;
    first = detect(*detector, *ws, frame());
    EXPECT_EQ(guard.allocations(), 0U);
  }
  ASSERT_GT(first.markers.size(), 0U);
  auto other = std::make_unique<DetectorWorkspace>();
  const Detections& second = detect(*detector, *other, frame());
  ASSERT_EQ(first.markers.size(), second.markers.size());
  for (std::size_t i = 0; i < first.markers.size(); ++i) {
    EXPECT_EQ(first.markers[i].id, second.markers[i].id);
    EXPECT_EQ(first.markers[i].confidence, second.markers[i].confidence);
    // The bits, not the values: run to run the corners must be identical.
    // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
    EXPECT_EQ(std::memcmp(first.markers[i].corners.data(), second.markers[i].corners.data(),
                          sizeof(first.markers[i].corners)),
              0);
  }
}

TEST_F(PatternDetectionTest, ConfidenceThresholdIsTheDetectorsParameter) {
  SyntheticScene scene;
  make_scene(SceneSet::kEasy, *family, 7004, &scene);
  render(scene);
  const std::size_t found = detect(*detector, *ws, frame()).markers.size();
  ASSERT_GT(found, 0U);
  DetectorParams strict;
  strict.min_pattern_confidence = 1.0;  // no rendered picture correlates perfectly
  auto picky = std::make_unique<Detector>();
  ASSERT_TRUE(make_detector(*family, strict, picky.get()).is_ok());
  EXPECT_EQ(detect(*picky, *ws, frame()).markers.size(), 0U);
  strict.min_pattern_confidence = 1.5;
  EXPECT_EQ(make_detector(*family, strict, picky.get()).code(), StatusCode::kInvalidArgument);
}

TEST(PatternFamilyTest, PrintedMarkerIsBorderQuarterAndPatternInnerHalf) {
  auto set = std::make_unique<PatternSet>();
  const PatternGrid g = asymmetric_grid(4);
  ASSERT_TRUE(set->add_upright(g, "g").is_ok());
  const MarkerFamily& f = set->family();
  ASSERT_EQ(f.print_squares(), 32);
  EXPECT_EQ(f.cells_per_side(), 4);
  for (int r = 0; r < 32; ++r) {
    for (int c = 0; c < 32; ++c) {
      const bool border = r < 8 || c < 8 || r >= 24 || c >= 24;
      const int expected = border ? 0 : g[static_cast<std::size_t>((r - 8) * kSide + (c - 8))];
      ASSERT_EQ(f.printed_grey(0, r, c), expected) << r << "," << c;
    }
  }
}

}  // namespace
}  // namespace arkin::vision
