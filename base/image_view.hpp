// ImageView<Pixel>: a non-owning view of a 2-D image in caller-owned memory.
// Row-major; stride is in pixels (>= width). Pixel centres sit at integer coordinates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace arkin {

using Gray8 = std::uint8_t;

struct Rgb8 {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};
static_assert(sizeof(Rgb8) == 3, "Rgb8 must be packed: frames are handed to OpenCV as CV_8UC3");

template <typename Pixel>
class ImageView {
 public:
  ImageView() noexcept = default;
  ImageView(Pixel* data, int width, int height, int stride) noexcept
      : data_(data), width_(width), height_(height), stride_(stride) {}
  ImageView(Pixel* data, int width, int height) noexcept : ImageView(data, width, height, width) {}

  // A read-only view converts implicitly from a writable one.
  template <typename Other, typename = std::enable_if_t<std::is_same_v<const Other, Pixel>>>
  ImageView(const ImageView<Other>& other) noexcept  // NOLINT(google-explicit-constructor)
      : data_(other.data()), width_(other.width()), height_(other.height()), stride_(other.stride()) {}

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] int stride() const noexcept { return stride_; }
  [[nodiscard]] bool empty() const noexcept { return data_ == nullptr || width_ <= 0 || height_ <= 0; }
  [[nodiscard]] Pixel* data() const noexcept { return data_; }
  [[nodiscard]] Pixel* row(int y) const noexcept { return data_ + static_cast<std::ptrdiff_t>(y) * stride_; }
  [[nodiscard]] Pixel& at(int x, int y) const noexcept { return row(y)[x]; }
  [[nodiscard]] bool contains(int x, int y) const noexcept { return x >= 0 && y >= 0 && x < width_ && y < height_; }

  // A rectangular window of this view (the caller keeps it inside the image).
  [[nodiscard]] ImageView sub(int x, int y, int width, int height) const noexcept {
    return ImageView(row(y) + x, width, height, stride_);
  }

 private:
  Pixel* data_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;
};

// Owning fixed-capacity image storage for workspaces, sized at build time. Holds MaxWidth x MaxHeight frames in
// either orientation (portrait MaxHeight x MaxWidth too).
template <typename Pixel, int MaxWidth, int MaxHeight>
class StaticImage {
 public:
  // False when the size exceeds the capacity; the view then stays empty.
  bool reshape(int width, int height) noexcept {
    const bool landscape = width <= MaxWidth && height <= MaxHeight;
    const bool portrait = width <= MaxHeight && height <= MaxWidth;
    if (width <= 0 || height <= 0 || !(landscape || portrait)) {
      width_ = height_ = 0;
      return false;
    }
    width_ = width;
    height_ = height;
    return true;
  }
  [[nodiscard]] ImageView<Pixel> view() noexcept { return {pixels_, width_, height_, width_}; }
  [[nodiscard]] ImageView<const Pixel> view() const noexcept { return {pixels_, width_, height_, width_}; }
  static constexpr int max_width() noexcept { return MaxWidth; }
  static constexpr int max_height() noexcept { return MaxHeight; }

 private:
  Pixel pixels_[static_cast<std::size_t>(MaxWidth) * MaxHeight]{};
  int width_ = 0;
  int height_ = 0;
};

}  // namespace arkin
