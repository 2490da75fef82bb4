// A V4L2 capture device (/dev/videoN) without OpenCV, for the firmware build: mmap streaming I/O with
// arkin::limits::kV4l2Buffers driver buffers mapped at open(), GREY or YUYV frames converted by the pure functions of
// hal/camera/pixel_formats.hpp. read() does no heap allocation: dequeue, convert, queue again. Capture thread only.
// (MJPEG cameras need a JPEG decoder: not in this source; ask such a camera for YUYV, most UVC cameras offer it.)
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "base/limits.hpp"
#include "base/status.hpp"
#include "hal/camera/camera_frame.hpp"
#include "hal/camera/pixel_formats.hpp"

namespace arkin::hal {

class V4l2Camera {
 public:
  V4l2Camera() = default;
  ~V4l2Camera();
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  // Opens `device` (a /dev/videoN path), asks for width x height (0 x 0: the device's current size) in YUYV,
  // else GREY, maps the buffers and starts streaming. The error names the device and what it refused.
  CameraOpenResult open(const std::string& device, int width = 0, int height = 0);

  // Waits (at most 2 s) for the next frame and converts it into `frame`. kTimeout when none came, kIoError on a
  // device error, the conversion's status for a buffer that does not match the negotiated format.
  Status read(CameraFrame& frame);

  void close() noexcept;
  [[nodiscard]] PixelFormat format() const noexcept { return format_; }

 private:
  struct Mapping {
    void* start = nullptr;
    std::size_t length = 0;
  };
  int fd_ = -1;
  bool streaming_ = false;
  PixelFormat format_ = PixelFormat::kYuyv;
  int width_ = 0, height_ = 0;
  std::size_t stride_ = 0;
  std::array<Mapping, arkin::limits::kV4l2Buffers> buffers_{};
  int buffer_count_ = 0;
  std::uint64_t sequence_ = 0;
};

}  // namespace arkin::hal
