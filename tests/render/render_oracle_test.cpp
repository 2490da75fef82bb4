// Host-only: the renderer against OpenCV as the oracle (projectPoints, fillConvexPoly) and a golden image.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "render/overlays.hpp"
#include "render/rasterizer.hpp"
#include "render/vrml_loader.hpp"
#include "tests/render/render_test_scenes.hpp"

namespace {

using namespace arkin::render;
using arkin::Pose3;
using arkin::Rgb8;

arkin::CameraIntrinsics lens(bool distorted) {
  arkin::CameraIntrinsics c;
  c.fx = 610;
  c.fy = 605;
  c.cx = 322.3;
  c.cy = 236.8;
  if (distorted) {
    c.distortion = {-0.21, 0.05, 0.0012, -0.0007, 0.0};
  }
  return c;
}

cv::Mat camera_matrix(const arkin::CameraIntrinsics& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}
cv::Mat dist_coeffs(const arkin::CameraIntrinsics& c) {
  return (cv::Mat_<double>(1, 5) << c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3],
          c.distortion[4]);
}

TEST(RenderOracle, VertexReprojectionAgreesWithProjectPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-0.45, 0.45), z(0.3, 4.0);
  for (bool distorted : {false, true}) {
    const arkin::CameraIntrinsics c = lens(distorted);
    const RenderCamera camera = make_render_camera(c, 0.05, 50).value();
    std::vector<cv::Point3d> points;
    for (int i = 0; i < 2000; ++i) {
      const double depth = z(rng);
      points.emplace_back(xy(rng) * depth, xy(rng) * depth * 0.75, depth);
    }
    std::vector<cv::Point2d> expected;
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(c), dist_coeffs(c), expected);
    double worst = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2f p = project_vertex(camera, static_cast<float>(points[i].x), static_cast<float>(points[i].y),
                                               static_cast<float>(points[i].z));
      worst = std::max(worst, std::hypot(p.x() - expected[i].x, p.y() - expected[i].y));
    }
    EXPECT_LT(worst, 0.1) << "distorted " << distorted;
    EXPECT_LT(worst, 0.002) << "distorted " << distorted;  // what float actually achieves
  }
}

// Silhouette of `set` at `pose` by OpenCV: projectPoints of every vertex, fillConvexPoly of every triangle.
// fillConvexPoly also sets every pixel an edge touches, while a rasterizer samples pixel centres, so the
// oracle fills at `scale` x resolution (edge-touched ring 1/scale px wide) and is sampled at the centres.
cv::Mat oracle_mask(const MeshSet& set, const Pose3& T_cam_body, const arkin::CameraIntrinsics& c, int scale) {
  std::vector<cv::Point3d> points;
  for (const MeshVertex& v : set.vertices()) {
    const Eigen::Vector3d p = T_cam_body * Eigen::Vector3d(v.position[0], v.position[1], v.position[2]);
    points.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(c), dist_coeffs(c), pixels);
  double min_x = 1e9, min_y = 1e9, max_x = -1e9, max_y = -1e9;
  for (const cv::Point2d& p : pixels) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(min_x)) - 1);
  const int y0 = std::max(0, static_cast<int>(std::floor(min_y)) - 1);
  const int x1 = std::min(c.width - 1, static_cast<int>(std::ceil(max_x)) + 1);
  const int y1 = std::min(c.height - 1, static_cast<int>(std::ceil(max_y)) + 1);
  cv::Mat mask = cv::Mat::zeros(c.height, c.width, CV_8U);
  if (x1 < x0 || y1 < y0) {
    return mask;
  }
  cv::Mat super = cv::Mat::zeros((y1 - y0 + 1) * scale, (x1 - x0 + 1) * scale, CV_8U);
  for (const MeshTriangle& t : set.triangles()) {
    cv::Point poly[3];
    for (int k = 0; k < 3; ++k) {
      poly[k] = cv::Point(static_cast<int>(std::lround((pixels[t.v[k]].x - x0) * scale * 256)),
                          static_cast<int>(std::lround((pixels[t.v[k]].y - y0) * scale * 256)));
    }
    cv::fillConvexPoly(super, poly, 3, cv::Scalar(255), cv::LINE_8, 8);
  }
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      mask.at<std::uint8_t>(y, x) = super.at<std::uint8_t>((y - y0) * scale, (x - x0) * scale);
    }
  }
  return mask;
}

cv::Mat our_mask(const MeshSet& set, const Pose3& T_cam_body, const RenderCamera& camera, RasterTarget& target) {
  std::vector<Rgb8> pixels(static_cast<std::size_t>(camera.intrinsics.width) * camera.intrinsics.height);
  arkin::ImageView<Rgb8> frame(pixels.data(), camera.intrinsics.width, camera.intrinsics.height);
  EXPECT_TRUE(target.begin_frame(frame.width(), frame.height(), camera.far_m).is_ok());
  EXPECT_TRUE(draw_meshes(set, {&T_cam_body, 1}, camera, DrawOptions{}, target, frame).is_ok());
  cv::Mat mask(frame.height(), frame.width(), CV_8U);
  for (int y = 0; y < frame.height(); ++y) {
    for (int x = 0; x < frame.width(); ++x) {
      mask.at<std::uint8_t>(y, x) = frame.at(x, y) == Rgb8{0, 0, 0} ? 0 : 255;
    }
  }
  return mask;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat both, either;
  cv::bitwise_and(a, b, both);
  cv::bitwise_or(a, b, either);
  const double u = cv::countNonZero(either);
  return u > 0 ? cv::countNonZero(both) / u : 1.0;
}

MeshSet load_text(const std::string& text) {
  MeshSetBuilder builder;
  const LoadReport r = load_vrml_string(text, "oracle.wrl", "", builder);
  EXPECT_TRUE(r.ok) << r.error;
  return builder.build();
}

void expect_silhouettes_match(const MeshSet& set, double min_depth, double max_depth, int supersampling = 8,
                              int min_area = 2000) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), depth(min_depth, max_depth), angle(0.0, 3.14159);
  RasterTarget target(640, 480);
  double worst = 1.0;
  for (int i = 0; i < 50; ++i) {
    const arkin::CameraIntrinsics c = lens(i % 2 == 1);
    const RenderCamera camera = make_render_camera(c, 0.05, 50).value();
    const Eigen::Vector3d axis(unit(rng), unit(rng), unit(rng));
    const double z = depth(rng);
    const Pose3 pose = Pose3::from_axis_angle(axis, angle(rng), {0.12 * z * unit(rng), 0.09 * z * unit(rng), z});
    const cv::Mat ours = our_mask(set, pose, camera, target);
    const cv::Mat oracle = oracle_mask(set, pose, c, supersampling);
    ASSERT_GT(cv::countNonZero(oracle), min_area) << "pose " << i << " too small to measure";
    const double value = iou(ours, oracle);
    if (std::getenv("ARKIN_IOU_DEBUG") != nullptr) {
      cv::Mat a, b;
      cv::subtract(ours, oracle, a);
      cv::subtract(oracle, ours, b);
      std::printf("pose %d ours-only %d oracle-only %d area %d\n", i, cv::countNonZero(a), cv::countNonZero(b),
                  cv::countNonZero(oracle));
    }
    worst = std::min(worst, value);
    EXPECT_GE(value, 0.995) << "pose " << i;
  }
  std::printf("worst IoU over 50 poses: %.5f\n", worst);
}

TEST(RenderOracle, BoxSilhouettesMatchOpenCvAt50Poses) {
  expect_silhouettes_match(load_text("#VRML V2.0 utf8\nShape { geometry Box { size 0.3 0.22 0.26 } }"), 0.7, 1.4);
}

TEST(RenderOracle, CylinderSilhouettesMatchOpenCvAt50Poses) {
  expect_silhouettes_match(load_text("#VRML V2.0 utf8\nShape { geometry Cylinder { radius 0.12 height 0.35 } }"), 0.7,
                           1.4);
}

TEST(RenderOracle, SeedArmSilhouettesMatchOpenCvAt50Poses) {
  const std::string path = std::string(ARKIN_SOURCE_DIR) + "/models/seed_arm";
  MeshSetBuilder builder;
  bool any = false;
  for (const char* link : {"turret.wrl", "upper_arm.wrl", "forearm.wrl", "end_effector.wrl"}) {
    const std::string file = path + "/" + link;
    if (FILE* f = std::fopen(file.c_str(), "r")) {
      std::fclose(f);
      const LoadReport r = load_vrml_file(file, builder);
      ASSERT_TRUE(r.ok) << r.error;
      any = true;
    }
  }
  if (!any) {
    GTEST_SKIP() << "models/seed_arm/*.wrl not in the tree yet";
  }
  // Thin tubes: more edge per area, so the oracle's edge ring is made thinner (16x).
  expect_silhouettes_match(builder.build(), 0.5, 0.8, 16, 1500);
}

// Golden image: one overlay frame (meshes + ghost + axes + arrow + text + bar) at 320x240.
TEST(RenderOracle, OverlayFrameMatchesTheGoldenImage) {
  arkin::CameraIntrinsics c;
  c.width = 320;
  c.height = 240;
  c.fx = c.fy = 300;
  c.cx = 159.5;
  c.cy = 119.5;
  const RenderCamera camera = make_render_camera(c, 0.05, 20).value();
  const MeshSet set = load_text(
      "#VRML V2.0 utf8\n"
      "Shape { appearance Appearance { material Material { diffuseColor 0.9 0.4 0.1 } } geometry Box { size 0.3 0.2 "
      "0.25 } }\n"
      "Transform { translation 0.25 0 0 children Shape { appearance Appearance { material Material { diffuseColor 0.2 "
      "0.6 1 } }"
      " geometry Cylinder { radius 0.07 height 0.3 } } }\n");
  std::vector<Rgb8> pixels(320 * 240);
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      pixels[static_cast<std::size_t>(y) * 320 + x] = {static_cast<std::uint8_t>(40 + x / 8),
                                                       static_cast<std::uint8_t>(40 + y / 8), 60};
    }
  }
  arkin::ImageView<Rgb8> frame(pixels.data(), 320, 240);
  RasterTarget target(320, 240);
  ASSERT_TRUE(target.begin_frame(320, 240, camera.far_m).is_ok());
  const Pose3 pose = Pose3::from_axis_angle({0.3, 1, 0.2}, 0.7, {-0.05, 0.02, 1.2});
  ASSERT_TRUE(draw_meshes(set, {&pose, 1}, camera, DrawOptions{}, target, frame).is_ok());
  const Pose3 ghost_pose = Pose3::from_axis_angle({0.3, 1, 0.2}, 1.1, {0.05, -0.04, 1.3});
  DrawOptions ghost;
  ghost.alpha = 0.4f;
  ASSERT_TRUE(draw_meshes(set, {&ghost_pose, 1}, camera, ghost, target, frame).is_ok());
  draw_axes(frame, camera, pose, 0.15, 2.0f, "base");
  ArrowStyle arrow;
  arrow.name = "F";
  arrow.unit = "N";
  arrow.metres_per_unit = 0.01;
  draw_arrow(frame, camera, pose.t, {8, -6, 2}, arrow);
  draw_text(frame, 4, 4, "q1 0.52 rad\nstatus OK", TextStyle{});
  draw_bar(frame, 4, 220, 120, 8, 0.52, -3.14, 3.14, "q1");

  cv::Mat image(240, 320, CV_8UC3, pixels.data());
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  const std::string golden = std::string(ARKIN_RENDER_TEST_DATA) + "/golden_overlay.png";
  if (std::getenv("ARKIN_UPDATE_GOLDEN") != nullptr) {
    ASSERT_TRUE(cv::imwrite(golden, bgr));
  }
  const cv::Mat expected = cv::imread(golden, cv::IMREAD_COLOR);
  ASSERT_FALSE(expected.empty()) << golden;
  ASSERT_EQ(expected.size(), bgr.size());
  cv::Mat diff;
  cv::absdiff(expected, bgr, diff);
  const cv::Scalar mean = cv::mean(diff);
  cv::Mat gray;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  const int off = cv::countNonZero(gray > 24);
  EXPECT_LT(mean[0] + mean[1] + mean[2], 1.0);
  EXPECT_LE(off, 240 * 320 / 500) << "pixels differing by more than 24";
  // And the frame is not trivially the background: overlays and meshes are there.
  int changed = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      const Rgb8 p = pixels[static_cast<std::size_t>(y) * 320 + x];
      changed += !(p.r == 40 + x / 8 && p.g == 40 + y / 8 && p.b == 60);
    }
  }
  EXPECT_GT(changed, 5000);
}

}  // namespace
