#include "hal/camera/pixel_formats.hpp"

#include <algorithm>

namespace arkin::hal {

namespace {

std::uint8_t clamp_byte(int value) noexcept {
  return static_cast<std::uint8_t>(std::clamp(value, 0, 255));
}

}  // namespace

std::size_t packed_row_bytes(PixelFormat format, int width) noexcept {
  const auto w = static_cast<std::size_t>(std::max(width, 0));
  return format == PixelFormat::kYuyv ? 2 * w : w;
}

Rgb8 yuv_to_rgb(std::uint8_t y, std::uint8_t u, std::uint8_t v) noexcept {
  // R = 1.164 (Y-16) + 1.596 (V-128), G = 1.164 (Y-16) - 0.392 (U-128) - 0.813 (V-128), B = 1.164 (Y-16) +
  // 2.017 (U-128); coefficients in 8-bit fixed point, rounded (the classic integer form of BT.601).
  const int c = static_cast<int>(y) - 16, d = static_cast<int>(u) - 128, e = static_cast<int>(v) - 128;
  return {clamp_byte((298 * c + 409 * e + 128) >> 8), clamp_byte((298 * c - 100 * d - 208 * e + 128) >> 8),
          clamp_byte((298 * c + 516 * d + 128) >> 8)};
}

Status convert_to_frame(PixelFormat format, const std::uint8_t* data, std::size_t bytes, int width, int height,
                        std::size_t stride, CameraFrame& frame) noexcept {
  if (data == nullptr || width <= 0 || height <= 0) return {StatusCode::kInvalidArgument, "empty camera buffer"};
  if (format == PixelFormat::kYuyv && width % 2 != 0) {
    return {StatusCode::kInvalidArgument, "YUYV frames have an even width"};
  }
  const std::size_t row = packed_row_bytes(format, width);
  if (stride < row) return {StatusCode::kInvalidArgument, "camera buffer rows shorter than the frame width"};
  if (bytes < stride * static_cast<std::size_t>(height - 1) + row) {
    return {StatusCode::kInvalidArgument, "camera buffer shorter than the frame"};
  }
  if (!arkin::limits::frame_fits(width, height))
    return {StatusCode::kCapacityExceeded, "camera frame larger than the frame buffers"};
  frame.rgb.reshape(width, height);
  frame.gray.reshape(width, height);
  const ImageView<Rgb8> rgb = frame.rgb.view();
  const ImageView<Gray8> gray = frame.gray.view();
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* in = data + stride * static_cast<std::size_t>(y);
    Rgb8* out = rgb.row(y);
    Gray8* g = gray.row(y);
    if (format == PixelFormat::kGrey) {
      for (int x = 0; x < width; ++x) {
        g[x] = in[x];
        out[x] = {in[x], in[x], in[x]};
      }
      continue;
    }
    for (int x = 0; x < width; x += 2, in += 4) {
      g[x] = in[0];
      g[x + 1] = in[2];
      out[x] = yuv_to_rgb(in[0], in[1], in[3]);
      out[x + 1] = yuv_to_rgb(in[2], in[1], in[3]);
    }
  }
  return Status::ok();
}

}  // namespace arkin::hal
