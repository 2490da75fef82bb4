// The synthetic camera's fixed background: the clutter stays put while the noise changes, and rendering over a
// background rendered once gives render_synthetic's pixels exactly, in every optics and light condition.
#include "vision/synthetic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "base/heap_guard.hpp"
#include "vision/families.hpp"

namespace arkin::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Frames {
  std::unique_ptr<SyntheticWorkspace> workspace = std::make_unique<SyntheticWorkspace>();
  std::unique_ptr<SyntheticBackground> background = std::make_unique<SyntheticBackground>();
  std::vector<Gray8> direct, over;
};

SyntheticScene demo_like_scene() {
  SyntheticScene scene;
  scene.family = find_family("tag36h11");
  scene.clutter_shapes = 24;
  scene.blur_sigma_px = 0.6;
  scene.noise_sigma = 2.0;
  scene.clutter_seed = 0x5EED0000u;
  return scene;
}

void add_marker(SyntheticScene* scene, int id, double u, double v, double side_px, double tilt_deg) {
  const Pose3 T = marker_pose_for_pixel(scene->camera, u, v, side_px, 0.05, 0.3 * id, tilt_deg * kPi / 180.0, 0.7 * id);
  (void)scene->markers.push_back({id, 0.05, T, 0});
}

// Renders `scene` both ways and expects the same pixels and truth.
void expect_same_pixels(const SyntheticScene& scene, Frames* f, const char* what) {
  const int w = scene.camera.width, h = scene.camera.height;
  f->direct.assign(static_cast<std::size_t>(w) * h, 0);
  f->over.assign(static_cast<std::size_t>(w) * h, 1);
  SyntheticTruth truth_direct, truth_over;
  ASSERT_TRUE(render_synthetic(scene, *f->workspace, {f->direct.data(), w, h}, &truth_direct).is_ok()) << what;
  ASSERT_TRUE(render_synthetic_background(scene, *f->workspace, f->background.get()).is_ok()) << what;
  ASSERT_TRUE(render_synthetic(scene, *f->workspace, *f->background, {f->over.data(), w, h}, &truth_over).is_ok())
      << what;
  int differing = 0;
  for (std::size_t i = 0; i < f->direct.size(); ++i) differing += f->direct[i] != f->over[i] ? 1 : 0;
  EXPECT_EQ(differing, 0) << what;
  ASSERT_EQ(truth_direct.size(), truth_over.size()) << what;
  for (std::size_t k = 0; k < truth_direct.size(); ++k) {
    EXPECT_EQ(truth_direct[k].in_frame, truth_over[k].in_frame) << what;
    EXPECT_EQ(truth_direct[k].occluded, truth_over[k].occluded) << what;
    for (int c = 0; c < 4; ++c) EXPECT_EQ(truth_direct[k].corners[c], truth_over[k].corners[c]) << what;
  }
}

TEST(SyntheticBackground, RenderingOverItGivesRenderSyntheticsPixelsInEveryCondition) {
  Frames f;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SyntheticScene scene = demo_like_scene();
    scene.seed = seed;
    EXPECT_NO_FATAL_FAILURE(expect_same_pixels(scene, &f, "no markers"));
    add_marker(&scene, 0, 200.0 + 40.0 * seed, 300.0, 70.0, 30.0);
    add_marker(&scene, 1, 500.0, 120.0 + 20.0 * seed, 40.0, 50.0);
    EXPECT_NO_FATAL_FAILURE(expect_same_pixels(scene, &f, "two markers far apart"));
    add_marker(&scene, 2, 4.0, 470.0, 60.0, 20.0);   // cut by two edges of the frame
    add_marker(&scene, 3, 900.0, 200.0, 60.0, 0.0);  // wholly outside
    EXPECT_NO_FATAL_FAILURE(expect_same_pixels(scene, &f, "markers at and beyond the frame edge"));
    scene.occlusion = 0.3;
    EXPECT_NO_FATAL_FAILURE(expect_same_pixels(scene, &f, "occluded"));
    // Each optics on its own (together, one's slack could hide another's short reach), at its longest reach.
    for (const double angle : {0.0, kPi / 2, 0.7 * static_cast<double>(seed)}) {
      SyntheticScene motion = scene;
      motion.blur_sigma_px = 0.0;
      motion.motion_blur_px = 9.0 + 2.0 * static_cast<double>(seed);
      motion.motion_angle_rad = angle;
      EXPECT_NO_FATAL_FAILURE(expect_same_pixels(motion, &f, "motion blur only"));
    }
    SyntheticScene defocus = scene;
    defocus.blur_sigma_px = 0.0;
    defocus.defocus_radius_px = 8.0;
    EXPECT_NO_FATAL_FAILURE(expect_same_pixels(defocus, &f, "defocus only"));
    SyntheticScene gaussian = scene;
    gaussian.blur_sigma_px = 5.0;  // the 15 px radius cap
    EXPECT_NO_FATAL_FAILURE(expect_same_pixels(gaussian, &f, "a wide Gaussian only"));
    SyntheticScene light = scene;
    light.blur_sigma_px = 0.0;
    light.vignetting = 0.6;
    light.light_gradient = 0.5;
    light.light_angle_rad = 2.0;
    EXPECT_NO_FATAL_FAILURE(expect_same_pixels(light, &f, "uneven light only"));
    scene.motion_blur_px = 7.0 + seed;
    scene.motion_angle_rad = 0.4 * seed;
    scene.defocus_radius_px = 2.5;
    scene.blur_sigma_px = 1.3;
    scene.vignetting = 0.5;
    scene.light_gradient = 0.4;
    scene.light_angle_rad = 1.0;
    scene.dark_noise_sigma = 6.0;
    scene.jpeg_quality = 60;
    scene.contrast_gain = 0.7;
    EXPECT_NO_FATAL_FAILURE(expect_same_pixels(scene, &f, "every optics, light and sensor condition"));
    scene.camera.width = 480;  // portrait
    scene.camera.height = 640;
    scene.camera.cx = 239.5;
    scene.camera.cy = 319.5;
    EXPECT_NO_FATAL_FAILURE(expect_same_pixels(scene, &f, "portrait"));
  }
}

TEST(SyntheticBackground, TheClutterStaysPutWhileTheNoiseChanges) {
  Frames f;
  SyntheticScene scene = demo_like_scene();
  const int w = scene.camera.width, h = scene.camera.height;
  std::vector<Gray8> a(static_cast<std::size_t>(w) * h), b(a.size());
  const auto differing = [&] {
    int n = 0;
    for (std::size_t i = 0; i < a.size(); ++i) n += a[i] != b[i] ? 1 : 0;
    return n;
  };
  scene.noise_sigma = 0.0;
  scene.seed = 1;
  ASSERT_TRUE(render_synthetic(scene, *f.workspace, {a.data(), w, h}, nullptr).is_ok());
  scene.seed = 2;
  ASSERT_TRUE(render_synthetic(scene, *f.workspace, {b.data(), w, h}, nullptr).is_ok());
  EXPECT_EQ(differing(), 0) << "the background moved with the noise's seed";
  scene.noise_sigma = 2.0;
  ASSERT_TRUE(render_synthetic(scene, *f.workspace, {b.data(), w, h}, nullptr).is_ok());
  scene.seed = 1;
  ASSERT_TRUE(render_synthetic(scene, *f.workspace, {a.data(), w, h}, nullptr).is_ok());
  EXPECT_GT(differing(), w * h / 2) << "the noise did not change with the seed";
  scene.seed = 2;
  // Without a clutter seed (the benchmark sets), each seed is another table.
  scene.clutter_seed = 0;
  scene.noise_sigma = 0.0;
  ASSERT_TRUE(render_synthetic(scene, *f.workspace, {a.data(), w, h}, nullptr).is_ok());
  scene.seed = 1;
  ASSERT_TRUE(render_synthetic(scene, *f.workspace, {b.data(), w, h}, nullptr).is_ok());
  EXPECT_GT(differing(), w * h / 2);
}

TEST(SyntheticBackground, ABackgroundOfAnotherSceneIsRefused) {
  Frames f;
  SyntheticScene scene = demo_like_scene();
  std::vector<Gray8> pixels(static_cast<std::size_t>(scene.camera.width) * scene.camera.height);
  const ImageView<Gray8> frame(pixels.data(), scene.camera.width, scene.camera.height);
  EXPECT_EQ(render_synthetic(scene, *f.workspace, *f.background, frame, nullptr).code(),
            StatusCode::kInvalidArgument);  // never rendered
  ASSERT_TRUE(render_synthetic_background(scene, *f.workspace, f.background.get()).is_ok());
  SyntheticScene other = scene;
  other.clutter_seed += 1;
  EXPECT_EQ(render_synthetic(other, *f.workspace, *f.background, frame, nullptr).code(), StatusCode::kInvalidArgument);
  other = scene;
  other.blur_sigma_px = 1.0;
  EXPECT_EQ(render_synthetic(other, *f.workspace, *f.background, frame, nullptr).code(), StatusCode::kInvalidArgument);
  other = scene;
  other.clutter_seed = 0;
  EXPECT_EQ(render_synthetic_background(other, *f.workspace, f.background.get()).code(), StatusCode::kInvalidArgument);
}

TEST(SyntheticBackground, AFrameOverItAllocatesNothing) {
  ASSERT_TRUE(heap_guard::active());
  Frames f;
  SyntheticScene scene = demo_like_scene();
  add_marker(&scene, 0, 300.0, 260.0, 80.0, 35.0);
  add_marker(&scene, 1, 420.0, 150.0, 45.0, 20.0);
  std::vector<Gray8> pixels(static_cast<std::size_t>(scene.camera.width) * scene.camera.height);
  ASSERT_TRUE(render_synthetic_background(scene, *f.workspace, f.background.get()).is_ok());
  const heap_guard::Scope guard;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    scene.seed = seed;
    ASSERT_TRUE(render_synthetic(scene, *f.workspace, *f.background,
                                 {pixels.data(), scene.camera.width, scene.camera.height}, nullptr)
                    .is_ok());
  }
  EXPECT_EQ(guard.allocations(), 0U);
}

}  // namespace
}  // namespace arkin::vision
