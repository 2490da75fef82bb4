// Calibration files in OpenCV FileStorage and ROS camera_info YAML, and their error messages.
#include "vision/calibration_file.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace arkin::vision {
namespace {

constexpr const char* kOpenCv = R"(%YAML:1.0
---
calibration_time: "Sat 12 Dec 2026"
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 9.1234500000000003e+02, 0., 6.4050000000000000e+02, 0.,
       9.1000000000000000e+02, 3.6025000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -1.2e-01, 3.5e-02, 1.0e-03, -2.0e-03, 0. ]
avg_reprojection_error: 0.21
)";

constexpr const char* kRos = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [600.5, 0, 319.5, 0, 601.25, 239.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.25, 0.07, 0.0005, 0.0001, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [600.5, 0, 319.5, 0, 0, 601.25, 239.5, 0, 0, 0, 1, 0]
)";

TEST(VisionCalibrationFile, ReadsOpenCvFileStorage) {
  const CalibrationLoad c = parse_calibration(kOpenCv, "cam.yaml");
  ASSERT_TRUE(c.ok) << c.error;
  EXPECT_EQ(c.camera.width, 1280);
  EXPECT_EQ(c.camera.height, 720);
  EXPECT_DOUBLE_EQ(c.camera.fx, 912.345);
  EXPECT_DOUBLE_EQ(c.camera.fy, 910.0);
  EXPECT_DOUBLE_EQ(c.camera.cx, 640.5);
  EXPECT_DOUBLE_EQ(c.camera.cy, 360.25);
  EXPECT_DOUBLE_EQ(c.camera.distortion[0], -0.12);
  EXPECT_DOUBLE_EQ(c.camera.distortion[3], -0.002);
}

TEST(VisionCalibrationFile, ReadsRosCameraInfo) {
  const CalibrationLoad c = parse_calibration(kRos, "ost.yaml");
  ASSERT_TRUE(c.ok) << c.error;
  EXPECT_EQ(c.camera.width, 640);
  EXPECT_DOUBLE_EQ(c.camera.fx, 600.5);
  EXPECT_DOUBLE_EQ(c.camera.fy, 601.25);
  EXPECT_DOUBLE_EQ(c.camera.cy, 239.5);
  EXPECT_DOUBLE_EQ(c.camera.distortion[0], -0.25);
  EXPECT_DOUBLE_EQ(c.camera.distortion[4], 0.0);
}

TEST(VisionCalibrationFile, LoadsFromDiskAndNamesMissingFiles) {
  const std::string path = testing::TempDir() + "arkin_calib_test.yaml";
  {
    std::ofstream f(path);
    f << kRos;
  }
  const CalibrationLoad c = load_calibration_file(path);
  EXPECT_TRUE(c.ok) << c.error;
  std::remove(path.c_str());
  const CalibrationLoad missing = load_calibration_file("/nonexistent/cam.yaml");
  EXPECT_FALSE(missing.ok);
  EXPECT_EQ(missing.error, "/nonexistent/cam.yaml: cannot open calibration file");
}

TEST(VisionCalibrationFile, ErrorsNameFileLineAndProblem) {
  std::string text = kRos;
  text.replace(text.find("0, 0, 1]"), 8, "0, 0]");  // 8 numbers
  CalibrationLoad c = parse_calibration(text, "ost.yaml");
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.error, "ost.yaml:7: camera_matrix.data: expected 9 numbers (rows x cols), got 8");

  c = parse_calibration("image_width: 640\nimage_height: -3\ncamera_matrix:\n  rows: 3\n", "a.yaml");
  EXPECT_EQ(c.error, "a.yaml:2: image_height: expected a positive integer, got '-3'");

  c = parse_calibration("image_width: 640\nimage_height: 480\n", "b.yaml");
  EXPECT_EQ(c.error, "b.yaml: missing required key 'camera_matrix'");

  text = kOpenCv;
  text.replace(text.find("0., 0., 1. ]"), 12, "0., 0., x ]");
  c = parse_calibration(text, "cam.yaml");
  EXPECT_EQ(c.error, "cam.yaml:10: camera_matrix.data: expected a [ ... ] list of numbers, got 'x'");

  text = kRos;
  text.replace(text.find("cols: 5"), 7, "cols: 8");
  text.replace(text.find("0.0001, 0]"), 10, "0.0001, 0, 0, 0, 0]");
  c = parse_calibration(text, "ost.yaml");
  EXPECT_EQ(c.error,
            "ost.yaml:9: distortion_coefficients: expected 4 or 5 coefficients (k1 k2 p1 p2 [k3]) in one row or "
            "column, got 1x8");

  c = parse_calibration(
      "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
      "  data: [600, 1, 320, 0, 600, 240, 0, 0, 1]\n",
      "skew.yaml");
  EXPECT_EQ(c.error, "skew.yaml:3: camera_matrix: expected [fx 0 cx; 0 fy cy; 0 0 1] (zero skew)");

  c = parse_calibration("image_width: 640\ncamera_matrix:\n  data: [1, 2\n", "open.yaml");
  EXPECT_EQ(c.error, "open.yaml:3: sequence '[' not closed by ']'");
}

}  // namespace
}  // namespace arkin::vision
