// CameraFrame: one captured frame in static storage, colour and grayscale, with its capture time.
// Capture threads fill one through a TripleBuffer<CameraFrame>; the frame loop reads the latest.
#pragma once

#include <cstdint>
#include <string>

#include "base/image_view.hpp"
#include "base/limits.hpp"

namespace arkin::hal {

struct CameraFrame {
  StaticImage<Rgb8, arkin::limits::kMaxFrameWidth, arkin::limits::kMaxFrameHeight> rgb;
  StaticImage<Gray8, arkin::limits::kMaxFrameWidth, arkin::limits::kMaxFrameHeight> gray;
  std::int64_t capture_ns = 0;  // monotonic clock, when the frame was taken
  std::uint64_t sequence = 0;   // 1, 2, 3 ... per source; 0 = no frame yet
};

// What opening a camera source gave (OpenCvCamera, V4l2Camera): the frame size, or why not.
struct CameraOpenResult {
  bool ok = false;
  std::string error;  // why not, naming the device or file
  int width = 0;
  int height = 0;
  double fps = 0.0;  // as reported by the source; 0 when unknown
};

// Fills frame.gray from frame.rgb (ITU-R BT.601 luma, integer arithmetic: no heap, bounded).
void update_gray(CameraFrame& frame) noexcept;

}  // namespace arkin::hal
