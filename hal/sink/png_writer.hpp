// A small PNG encoder for the firmware build (no OpenCV, no zlib): 8-bit RGB, the image data in zlib *stored*
// blocks (no compression; a 640 x 480 frame is 922 kB). Readable by every PNG decoder. The writer streams through
// a caller's byte sink with a row buffer the caller owns, so writing a frame does not allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "base/image_view.hpp"

namespace arkin::png {

// CRC-32 (ISO 3309, as PNG chunks use) and Adler-32 (zlib's checksum), both incremental: pass the previous
// value (start: crc32 0, adler32 1).
[[nodiscard]] std::uint32_t crc32(std::uint32_t crc, const std::uint8_t* data, std::size_t size) noexcept;
[[nodiscard]] std::uint32_t adler32(std::uint32_t adler, const std::uint8_t* data, std::size_t size) noexcept;

// The encoded size of a width x height RGB image, in bytes.
[[nodiscard]] std::size_t encoded_size(int width, int height) noexcept;

// Where bytes go: a FILE, or memory in tests. Returns false on a write error (the encoder stops).
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual bool put(const std::uint8_t* data, std::size_t size) = 0;
};

class FileByteSink final : public ByteSink {
 public:
  explicit FileByteSink(std::FILE* file) noexcept : file_(file) {}
  bool put(const std::uint8_t* data, std::size_t size) override { return std::fwrite(data, 1, size, file_) == size; }

 private:
  std::FILE* file_;
};

// Encodes `image` into `out`. `row` must hold 1 + 3 * width bytes (filter byte + pixels). False when the image is
// empty, the row buffer too small, or the sink failed.
bool write_rgb(ImageView<const Rgb8> image, std::uint8_t* row, std::size_t row_capacity, ByteSink& out);

}  // namespace arkin::png
