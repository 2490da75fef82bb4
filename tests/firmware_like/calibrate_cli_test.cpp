// `arkin calibrate`, end to end: 15 views of a chessboard and of a ChArUco board are rendered through a
// known pinhole camera (fx, fy, cx, cy, mild barrel k1) into PNGs, the subcommand calibrates them back, and
// the written YAML must load with vision::load_calibration_file to the same intrinsics, within 1 % of the
// truth. Bad input: no board, too few views, an RMS above the limit, an unwritable output.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "base/camera.hpp"
#include "vision/calibration_file.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kOut = ARKIN_TEST_OUT;
constexpr int kViews = 15;

arkin::CameraIntrinsics truth() {
  arkin::CameraIntrinsics c;
  c.width = 640;
  c.height = 480;
  c.fx = 610.0;
  c.fy = 615.0;
  c.cx = 322.5;
  c.cy = 236.0;
  c.distortion = {-0.12, 0.0, 0.0, 0.0, 0.0};
  return c;
}

// A planar board texture: `pixels_per_m` texels per metre, texel (i, j) centred at board point
// ((i + 0.5) / ppm, (j + 0.5) / ppm) metres.
struct Texture {
  cv::Mat gray;
  double pixels_per_m = 0.0;
};

// View i of a deterministic set: tilts up to ~30 degrees about x and y, a little roll, 0.45..0.6 m away,
// the board centred near the optical axis (every view keeps the whole board in the frame).
Eigen::Isometry3d view_pose(int i) {
  const double rx = 0.5 * std::sin(1.3 * i + 0.4), ry = 0.5 * std::cos(0.9 * i), rz = 0.2 * std::sin(2.1 * i);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03 * std::sin(1.7 * i), 0.02 * std::cos(1.1 * i), 0.6 + 0.04 * std::sin(0.7 * i));
  return T;
}

constexpr int kSuper = 2;  // 2x2 supersampling against aliasing

// Each supersample's ray through the distorted camera, as undistorted normalised (x, y): the same for
// every view, so computed once.
cv::Mat undistorted_rays(const arkin::CameraIntrinsics& camera) {
  cv::Mat rays(camera.height * kSuper, camera.width * kSuper, CV_64FC2);
  for (int y = 0; y < rays.rows; ++y) {
    for (int x = 0; x < rays.cols; ++x) {
      const Eigen::Vector2d pixel((x + 0.5) / kSuper - 0.5, (y + 0.5) / kSuper - 0.5);
      const Eigen::Vector2d n = arkin::undistort_to_normalized(camera, pixel, 20);
      rays.at<cv::Vec2d>(y, x) = cv::Vec2d(n.x(), n.y());
    }
  }
  return rays;
}

// Renders the texture, centred on the board frame's origin, seen from T_cam_board through `camera`
// (with distortion): each supersample's ray meets the board plane.
cv::Mat render(const Texture& tex, const Eigen::Isometry3d& T_cam_board, const arkin::CameraIntrinsics& camera,
               const cv::Mat& rays) {
  const int w = rays.cols, h = rays.rows;
  Eigen::Matrix3d H;  // board (a, b, 1) -> camera ray, a and b relative to the texture centre
  H.col(0) = T_cam_board.linear().col(0);
  H.col(1) = T_cam_board.linear().col(1);
  H.col(2) = T_cam_board.translation();
  const Eigen::Matrix3d H_inv = H.inverse();
  const double half_w = tex.gray.cols / (2.0 * tex.pixels_per_m), half_h = tex.gray.rows / (2.0 * tex.pixels_per_m);
  cv::Mat map_x(h, w, CV_32FC1), map_y(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const cv::Vec2d& n = rays.at<cv::Vec2d>(y, x);
      const Eigen::Vector3d ab = H_inv * Eigen::Vector3d(n[0], n[1], 1.0);
      float u = -1000.0f, v = -1000.0f;
      if (ab.z() > 0.0) {
        u = static_cast<float>((ab.x() / ab.z() + half_w) * tex.pixels_per_m - 0.5);
        v = static_cast<float>((ab.y() / ab.z() + half_h) * tex.pixels_per_m - 0.5);
      }
      map_x.at<float>(y, x) = u;
      map_y.at<float>(y, x) = v;
    }
  }
  cv::Mat super, out;
  cv::remap(tex.gray, super, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(90));
  cv::resize(super, out, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_AREA);
  return out;
}

// 9x6 inner corners (10x7 squares of 30 mm), one white square of margin.
Texture chessboard_texture() {
  constexpr int kSquarePx = 100;
  Texture t;
  t.gray = cv::Mat(9 * kSquarePx, 12 * kSquarePx, CV_8UC1, cv::Scalar(235));
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 10; ++c) {
      if ((r + c) % 2 == 0) {
        t.gray(cv::Rect((c + 1) * kSquarePx, (r + 1) * kSquarePx, kSquarePx, kSquarePx)).setTo(cv::Scalar(20));
      }
    }
  }
  t.pixels_per_m = kSquarePx / 0.03;
  return t;
}

// 7x5 squares of 40 mm with 30 mm DICT_4X4_50 markers, one white square of margin.
Texture charuco_texture() {
  constexpr int kSquarePx = 100;
  const cv::Ptr<cv::aruco::CharucoBoard> board =
      cv::aruco::CharucoBoard::create(7, 5, 0.04f, 0.03f, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50));
  Texture t;
  board->draw(cv::Size(9 * kSquarePx, 7 * kSquarePx), t.gray, kSquarePx, 1);
  t.pixels_per_m = kSquarePx / 0.04;
  return t;
}

// Board corners inside the frame with a margin (the renderer would otherwise cut the board).
bool board_fits(const Texture& tex, const Eigen::Isometry3d& T, const arkin::CameraIntrinsics& camera) {
  const double hw = tex.gray.cols / (2.0 * tex.pixels_per_m), hh = tex.gray.rows / (2.0 * tex.pixels_per_m);
  for (const auto& [a, b] : {std::pair{-hw, -hh}, std::pair{hw, -hh}, std::pair{hw, hh}, std::pair{-hw, hh}}) {
    const Eigen::Vector2d p = arkin::project(camera, T * Eigen::Vector3d(a, b, 0.0));
    if (p.x() < 2 || p.y() < 2 || p.x() > camera.width - 3 || p.y() > camera.height - 3) return false;
  }
  return true;
}

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

CliRun run_arkin(const std::string& arguments) {
  CliRun r;
  const std::string command = std::string(ARKIN_EXE) + " calibrate " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.output.append(buffer, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The printed "fx F fy F cx F cy F" line.
bool printed_intrinsics(const std::string& output, double* fx, double* fy, double* cx, double* cy) {
  const std::size_t at = output.find("\nfx ");
  return at != std::string::npos &&
         std::sscanf(output.c_str() + at + 1, "fx %lf fy %lf cx %lf cy %lf", fx, fy, cx, cy) == 4;
}

class CalibrateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const arkin::CameraIntrinsics camera = truth();
    fs::remove_all(kOut);
    for (const char* folder : {"chess", "charuco", "few", "blank"}) fs::create_directories(kOut + "/" + folder);
    const Texture chess = chessboard_texture(), charuco = charuco_texture();
    const cv::Mat rays = undistorted_rays(camera);
    char name[64];
    for (int i = 0; i < kViews; ++i) {
      const Eigen::Isometry3d T = view_pose(i);
      ASSERT_TRUE(board_fits(chess, T, camera)) << "chessboard view " << i;
      ASSERT_TRUE(board_fits(charuco, T, camera)) << "charuco view " << i;
      std::snprintf(name, sizeof name, "/view_%02d.png", i);
      const cv::Mat chess_view = render(chess, T, camera, rays);
      ASSERT_TRUE(cv::imwrite(kOut + "/chess" + name, chess_view));
      ASSERT_TRUE(cv::imwrite(kOut + "/charuco" + name, render(charuco, T, camera, rays)));
      if (i < 3) {
        ASSERT_TRUE(cv::imwrite(kOut + "/few" + name, chess_view));
      }
      if (i < 4) {  // a scene with no board: smooth gradient plus a few blobs
        cv::Mat blank(camera.height, camera.width, CV_8UC1);
        for (int y = 0; y < blank.rows; ++y) {
          for (int x = 0; x < blank.cols; ++x)
            blank.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(60 + (x + y + 40 * i) / 8);
        }
        cv::circle(blank, cv::Point(200 + 30 * i, 240), 60, cv::Scalar(220), -1);
        ASSERT_TRUE(cv::imwrite(kOut + "/blank" + name, blank));
      }
    }
  }

  // Calibrates `source`, checks the printed and the written intrinsics against the truth (1 %) and each other.
  static void expect_recovers_truth(const std::string& arguments, const std::string& yaml) {
    const CliRun r = run_arkin(arguments + " --out " + yaml);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("views 15 of 15 frames"), std::string::npos) << r.output;
    double fx, fy, cx, cy, rms;
    ASSERT_TRUE(printed_intrinsics(r.output, &fx, &fy, &cx, &cy)) << r.output;
    const std::size_t at = r.output.find("rms_reprojection_px ");
    ASSERT_NE(at, std::string::npos);
    ASSERT_EQ(std::sscanf(r.output.c_str() + at, "rms_reprojection_px %lf", &rms), 1);
    EXPECT_LT(rms, 0.5) << "synthetic views reproject to a fraction of a pixel";
    const arkin::CameraIntrinsics t = truth();
    EXPECT_NEAR(fx, t.fx, 0.01 * t.fx);
    EXPECT_NEAR(fy, t.fy, 0.01 * t.fy);
    EXPECT_NEAR(cx, t.cx, 0.01 * t.cx);
    EXPECT_NEAR(cy, t.cy, 0.01 * t.cy);
    const arkin::vision::CalibrationLoad load = arkin::vision::load_calibration_file(yaml);
    ASSERT_TRUE(load.ok) << load.error;
    EXPECT_EQ(load.camera.width, 640);
    EXPECT_EQ(load.camera.height, 480);
    EXPECT_NEAR(load.camera.fx, fx, 1e-5);
    EXPECT_NEAR(load.camera.fy, fy, 1e-5);
    EXPECT_NEAR(load.camera.cx, cx, 1e-5);
    EXPECT_NEAR(load.camera.cy, cy, 1e-5);
    EXPECT_NEAR(load.camera.distortion[0], t.distortion[0], 0.03) << "k1 of the barrel distortion";
  }
};

TEST_F(CalibrateCli, chessboard_views_recover_the_pinhole_camera) {
  expect_recovers_truth("--source " + kOut + "/chess/view_%02d.png --chessboard 9x6 --square-m 0.03",
                        kOut + "/chess.yaml");
}

TEST_F(CalibrateCli, charuco_views_recover_the_pinhole_camera) {
  expect_recovers_truth(
      "--source " + kOut + "/charuco/view_%02d.png --charuco 7x5 --square-m 0.04 --marker-m 0.03 --dict DICT_4X4_50",
      kOut + "/charuco.yaml");
}

TEST_F(CalibrateCli, no_board_in_any_frame_is_a_clear_error) {
  const CliRun r = run_arkin("--source " + kOut + "/blank/view_%02d.png --chessboard 9x6 --square-m 0.03 --out " +
                             kOut + "/blank.yaml");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no chessboard 9x6 found in any of 4 frames"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(kOut + "/blank.yaml"));
}

TEST_F(CalibrateCli, too_few_views_are_refused) {
  const CliRun r =
      run_arkin("--source " + kOut + "/few/view_%02d.png --chessboard 9x6 --square-m 0.03 --out " + kOut + "/few.yaml");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("refusing: 3 usable views of the chessboard in 3 frames, need at least 10"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(kOut + "/few.yaml"));
}

TEST_F(CalibrateCli, rms_above_the_limit_is_refused) {
  const CliRun r = run_arkin("--source " + kOut +
                             "/chess/view_%02d.png --chessboard 9x6 --square-m 0.03 --max-rms 0.0001 "
                             "--out " +
                             kOut + "/strict.yaml");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("is above --max-rms 0.0001 px"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(kOut + "/strict.yaml"));
}

TEST_F(CalibrateCli, unwritable_output_is_an_error_before_any_capture) {
  // The parent "folder" is a regular file: no user, root included, can create the output there.
  const CliRun r = run_arkin("--source " + kOut + "/chess/view_%02d.png --chessboard 9x6 --square-m 0.03 --out " +
                             kOut + "/chess/view_00.png/calib.yaml");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("calib.yaml: cannot write"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("frame 0:"), std::string::npos) << "checked before reading frames";
}

TEST_F(CalibrateCli, bad_arguments_are_usage_errors) {
  EXPECT_EQ(run_arkin("--source x.png --chessboard 9 --square-m 0.03 --out " + kOut + "/x.yaml").exit_code, 2);
  EXPECT_EQ(
      run_arkin("--source x.png --charuco 7x5 --square-m 0.04 --marker-m 0.05 --out " + kOut + "/x.yaml").exit_code, 2);
  const CliRun r =
      run_arkin("--source " + kOut + "/none_%02d.png --chessboard 9x6 --square-m 0.03 --out " + kOut + "/x.yaml");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--source"), std::string::npos) << r.output;
}

}  // namespace
