// Camera sources through OpenCV (host side, arkin::hal_opencv): a V4L2 device (/dev/videoN), a video
// file, or an image sequence (a printf pattern such as "frames/%04d.png", or a list of files).
// They run on the capture thread; OpenCV may allocate there, never on the frame loop.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "base/status.hpp"
#include "hal/camera/camera_frame.hpp"

namespace arkin::hal {

class OpenCvCamera {
 public:
  OpenCvCamera();
  ~OpenCvCamera();
  OpenCvCamera(const OpenCvCamera&) = delete;
  OpenCvCamera& operator=(const OpenCvCamera&) = delete;

  // "/dev/video0" (V4L2, asks for width x height when given), a video file, or a printf image pattern.
  CameraOpenResult open(const std::string& source, int width = 0, int height = 0);
  // An explicit list of image files, played in order.
  CameraOpenResult open_images(std::vector<std::string> files);

  // Reads the next frame into `frame` (rgb + gray, capture time, sequence). kNotFound at the end of a
  // file or sequence; kCapacityExceeded for frames larger than the static capacity; kIoError on a
  // device error.
  Status read(CameraFrame& frame);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace arkin::hal
