// CameraFrame: one captured frame in static storage, colour and grayscale, with its capture time.
// Capture threads fill one through a TripleBuffer<CameraFrame>; the frame loop reads the latest.
#pragma once

#include <cstdint>

#include "base/image_view.hpp"
#include "base/limits.hpp"

namespace arkin::hal {

struct CameraFrame {
  StaticImage<Rgb8, arkin::limits::kMaxFrameWidth, arkin::limits::kMaxFrameHeight> rgb;
  StaticImage<Gray8, arkin::limits::kMaxFrameWidth, arkin::limits::kMaxFrameHeight> gray;
  std::int64_t capture_ns = 0;  // monotonic clock, when the frame was taken
  std::uint64_t sequence = 0;   // 1, 2, 3 ... per source; 0 = no frame yet
};

// Fills frame.gray from frame.rgb (ITU-R BT.601 luma, integer arithmetic: no heap, bounded).
void update_gray(CameraFrame& frame) noexcept;

}  // namespace arkin::hal
