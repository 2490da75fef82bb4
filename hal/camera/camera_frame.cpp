#include "hal/camera/camera_frame.hpp"

namespace arkin::hal {

void update_gray(CameraFrame& frame) noexcept {
  const ImageView<const Rgb8> rgb = static_cast<const CameraFrame&>(frame).rgb.view();
  if (!frame.gray.reshape(rgb.width(), rgb.height())) {
    return;
  }
  const ImageView<Gray8> gray = frame.gray.view();
  for (int y = 0; y < rgb.height(); ++y) {
    const Rgb8* in = rgb.row(y);
    Gray8* out = gray.row(y);
    for (int x = 0; x < rgb.width(); ++x) {
      // 0.299 R + 0.587 G + 0.114 B in 16-bit fixed point, rounded.
      out[x] = static_cast<Gray8>((19595u * in[x].r + 38470u * in[x].g + 7471u * in[x].b + 32768u) >> 16);
    }
  }
}

}  // namespace arkin::hal
