// Camera calibration files -> CameraIntrinsics (start-up only; allocates, never used in the frame loop).
//
// Reads the two YAML flavours calibration tools write, without OpenCV:
//   OpenCV FileStorage (cv::calibrateCamera tools):  camera_matrix: !!opencv-matrix {rows, cols, dt, data: [...]}
//   ROS camera_info (camera_calibration):            camera_matrix: {rows, cols, data: [...]} as a block map
// Both name image_width, image_height, camera_matrix (3x3, row-major, zero skew) and distortion_coefficients
// (k1 k2 p1 p2 [k3], 1x4 / 1x5 / 4x1 / 5x1; absent = no distortion). Errors name file:line and the problem.
#pragma once

#include <string>

#include "base/camera.hpp"

namespace arkin::vision {

struct CalibrationLoad {
  bool ok = false;
  CameraIntrinsics camera;
  std::string error;  // "cam.yaml:7: camera_matrix: expected 9 numbers in data, got 8" when !ok
};

CalibrationLoad load_calibration_file(const std::string& path);
// Same, from text already in memory; `name` is used in error messages.
CalibrationLoad parse_calibration(const std::string& text, const std::string& name);

}  // namespace arkin::vision
