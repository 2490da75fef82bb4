#include "hal/sink/png_writer.hpp"

#include <array>

namespace arkin::png {

namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

constexpr std::size_t kStoredBlock = 65535;  // the largest stored deflate block

void put_be32(std::uint8_t* p, std::uint32_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

std::size_t raw_size(int width, int height) noexcept {
  return static_cast<std::size_t>(height) * (1 + 3 * static_cast<std::size_t>(width));
}

std::size_t idat_size(std::size_t raw) noexcept {
  const std::size_t blocks = raw == 0 ? 1 : (raw + kStoredBlock - 1) / kStoredBlock;
  return 2 + blocks * 5 + raw + 4;  // zlib header, block headers, data, Adler-32
}

// One chunk written in pieces: length and type first, data through add(), the CRC at finish().
class Chunk {
 public:
  Chunk(ByteSink& out, const char* type, std::uint32_t length) : out_(out) {
    std::uint8_t head[8];
    put_be32(head, length);
    for (int i = 0; i < 4; ++i) head[4 + i] = static_cast<std::uint8_t>(type[i]);
    ok_ = out_.put(head, 8);
    crc_ = crc32(0, head + 4, 4);
  }
  void add(const std::uint8_t* data, std::size_t size) {
    if (!ok_ || size == 0) return;
    crc_ = crc32(crc_, data, size);
    ok_ = out_.put(data, size);
  }
  bool finish() {
    std::uint8_t tail[4];
    put_be32(tail, crc_);
    return ok_ && out_.put(tail, 4);
  }

 private:
  ByteSink& out_;
  std::uint32_t crc_ = 0;
  bool ok_ = true;
};

}  // namespace

std::uint32_t crc32(std::uint32_t crc, const std::uint8_t* data, std::size_t size) noexcept {
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = kCrcTable[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t adler32(std::uint32_t adler, const std::uint8_t* data, std::size_t size) noexcept {
  constexpr std::uint32_t kMod = 65521;
  std::uint32_t a = adler & 0xFFFFu, b = adler >> 16;
  while (size > 0) {
    const std::size_t n = size < 5552 ? size : 5552;  // the most bytes before b can overflow 32 bits
    for (std::size_t i = 0; i < n; ++i) {
      a += data[i];
      b += a;
    }
    a %= kMod;
    b %= kMod;
    data += n;
    size -= n;
  }
  return (b << 16) | a;
}

std::size_t encoded_size(int width, int height) noexcept {
  if (width <= 0 || height <= 0) return 0;
  return 8 + (12 + 13) + (12 + idat_size(raw_size(width, height))) + 12;
}

bool write_rgb(ImageView<const Rgb8> image, std::uint8_t* row, std::size_t row_capacity, ByteSink& out) {
  const int width = image.width(), height = image.height();
  const std::size_t row_bytes = 1 + 3 * static_cast<std::size_t>(width);
  if (width <= 0 || height <= 0 || row == nullptr || row_capacity < row_bytes) return false;
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (!out.put(kSignature, 8)) return false;

  std::uint8_t ihdr[13] = {};
  put_be32(ihdr, static_cast<std::uint32_t>(width));
  put_be32(ihdr + 4, static_cast<std::uint32_t>(height));
  ihdr[8] = 8;  // bit depth
  ihdr[9] = 2;  // colour type: RGB; compression, filter, interlace 0
  Chunk header(out, "IHDR", 13);
  header.add(ihdr, 13);
  if (!header.finish()) return false;

  const std::size_t raw = raw_size(width, height);
  Chunk data(out, "IDAT", static_cast<std::uint32_t>(idat_size(raw)));
  static constexpr std::uint8_t kZlibHeader[2] = {0x78, 0x01};  // deflate, 32 K window, no dictionary
  data.add(kZlibHeader, 2);
  std::uint32_t adler = 1;
  std::size_t left_in_block = 0, written = 0;
  for (int y = 0; y < height; ++y) {
    row[0] = 0;  // filter: none
    const Rgb8* pixels = image.row(y);
    for (int x = 0; x < width; ++x) {
      row[1 + 3 * static_cast<std::size_t>(x)] = pixels[x].r;
      row[2 + 3 * static_cast<std::size_t>(x)] = pixels[x].g;
      row[3 + 3 * static_cast<std::size_t>(x)] = pixels[x].b;
    }
    adler = adler32(adler, row, row_bytes);
    // The row may straddle stored blocks: each block is headed by BFINAL/BTYPE=00, LEN and NLEN.
    std::size_t done = 0;
    while (done < row_bytes) {
      if (left_in_block == 0) {
        const std::size_t len = raw - written < kStoredBlock ? raw - written : kStoredBlock;
        const bool final = written + len == raw;
        const std::uint8_t block[5] = {static_cast<std::uint8_t>(final ? 1 : 0), static_cast<std::uint8_t>(len),
                                       static_cast<std::uint8_t>(len >> 8), static_cast<std::uint8_t>(~len),
                                       static_cast<std::uint8_t>(~len >> 8)};
        data.add(block, 5);
        left_in_block = len;
      }
      const std::size_t n = row_bytes - done < left_in_block ? row_bytes - done : left_in_block;
      data.add(row + done, n);
      done += n;
      left_in_block -= n;
      written += n;
    }
  }
  std::uint8_t trailer[4];
  put_be32(trailer, adler);
  data.add(trailer, 4);
  if (!data.finish()) return false;
  Chunk end(out, "IEND", 0);
  return end.finish();
}

}  // namespace arkin::png
