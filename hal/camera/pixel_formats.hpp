// Pixel formats of V4L2 capture buffers, converted into a CameraFrame (rgb + gray). Pure functions on a
// buffer the driver filled: no heap, bounded by the frame's size; the V4L2 source (hal/camera/v4l2_camera.hpp)
// calls them on the capture thread, and the unit tests call them on hand-made buffers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "base/status.hpp"
#include "hal/camera/camera_frame.hpp"

namespace arkin::hal {

// The formats the V4L2 source takes: 8-bit grey (V4L2_PIX_FMT_GREY) and packed YUV 4:2:2 (V4L2_PIX_FMT_YUYV,
// Y0 U Y1 V, the format every UVC camera offers).
enum class PixelFormat : std::uint8_t { kGrey, kYuyv };

// Bytes of one row without padding (width for GREY, 2 * width for YUYV).
[[nodiscard]] std::size_t packed_row_bytes(PixelFormat format, int width) noexcept;

// Fills frame.rgb and frame.gray (width x height) from `data` (`bytes` long, rows `stride` bytes apart).
//   GREY: gray is the buffer, rgb its grey copy.
//   YUYV: gray is Y (no rounding trip through RGB); rgb is ITU-R BT.601 limited range (Y 16..235, C 16..240)
//         in integer arithmetic, clamped to 0..255.
// kInvalidArgument when the size is not positive, YUYV width is odd, stride < packed_row_bytes, or the buffer
// is shorter than stride * (height - 1) + packed_row_bytes; kCapacityExceeded when the frame exceeds
// CameraFrame's static capacity. The frame is untouched on error.
Status convert_to_frame(PixelFormat format, const std::uint8_t* data, std::size_t bytes, int width, int height,
                        std::size_t stride, CameraFrame& frame) noexcept;

// One YUYV pixel (BT.601 limited range) to RGB, the conversion convert_to_frame uses.
[[nodiscard]] Rgb8 yuv_to_rgb(std::uint8_t y, std::uint8_t u, std::uint8_t v) noexcept;

}  // namespace arkin::hal
