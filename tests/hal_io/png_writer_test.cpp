// The firmware build's PNG writer: checksums against their published check values, and the file read back by an
// independent reader of the format (chunks, CRCs, zlib stored blocks, Adler-32), and by OpenCV on the host.
#include "hal/sink/png_writer.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "base/heap_guard.hpp"
#include "hal/sink/frame_sink.hpp"

#if ARKIN_TEST_WITH_OPENCV
#include <opencv2/imgcodecs.hpp>
#endif

namespace {

class MemorySink final : public arkin::png::ByteSink {
 public:
  bool put(const std::uint8_t* data, std::size_t size) override {
    bytes.insert(bytes.end(), data, data + size);
    return true;
  }
  std::vector<std::uint8_t> bytes;
};

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

// Bit by bit, not the writer's table: an independent CRC-32.
std::uint32_t slow_crc(const std::uint8_t* data, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= data[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

struct Decoded {
  int width = 0, height = 0;
  std::vector<std::uint8_t> raw;  // filter byte + RGB per row
  bool ok = false;
};

Decoded read_stored_png(const std::vector<std::uint8_t>& f) {
  Decoded d;
  static const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (f.size() < 8 || std::memcmp(f.data(), sig, 8) != 0) return d;
  std::size_t at = 8;
  std::vector<std::uint8_t> idat;
  bool end = false;
  while (at + 12 <= f.size() && !end) {
    const std::uint32_t len = be32(&f[at]);
    const std::string type(reinterpret_cast<const char*>(&f[at + 4]), 4);
    if (at + 12 + len > f.size()) return d;
    if (slow_crc(&f[at + 4], 4 + len) != be32(&f[at + 8 + len])) return d;
    const std::uint8_t* body = &f[at + 8];
    if (type == "IHDR") {
      d.width = static_cast<int>(be32(body));
      d.height = static_cast<int>(be32(body + 4));
      if (body[8] != 8 || body[9] != 2) return d;
    } else if (type == "IDAT") {
      idat.insert(idat.end(), body, body + len);
    } else if (type == "IEND") {
      end = true;
    }
    at += 12 + len;
  }
  if (!end || at != f.size() || idat.size() < 6 || ((idat[0] << 8) | idat[1]) % 31 != 0) return d;
  std::size_t p = 2;
  bool final = false;
  while (!final && p + 5 <= idat.size()) {
    final = (idat[p] & 1) != 0;
    if ((idat[p] >> 1) != 0) return d;  // stored blocks only
    const unsigned len = idat[p + 1] | (idat[p + 2] << 8);
    const unsigned nlen = idat[p + 3] | (idat[p + 4] << 8);
    if ((len ^ 0xFFFFu) != nlen || p + 5 + len > idat.size()) return d;
    d.raw.insert(d.raw.end(), &idat[p + 5], &idat[p + 5] + len);
    p += 5 + len;
  }
  if (!final || p + 4 != idat.size()) return d;
  d.ok = arkin::png::adler32(1, d.raw.data(), d.raw.size()) == be32(&idat[p]);
  return d;
}

TEST(PngWriter, ChecksumsMatchTheirCheckValues) {
  const auto* text = reinterpret_cast<const std::uint8_t*>("123456789");
  EXPECT_EQ(arkin::png::crc32(0, text, 9), 0xCBF43926u);
  EXPECT_EQ(arkin::png::crc32(arkin::png::crc32(0, text, 4), text + 4, 5), 0xCBF43926u);
  const auto* wiki = reinterpret_cast<const std::uint8_t*>("Wikipedia");
  EXPECT_EQ(arkin::png::adler32(1, wiki, 9), 0x11E60398u);
  // Long input: the modulo is taken before the sums overflow.
  const std::vector<std::uint8_t> ones(100000, 0xFF);
  std::uint64_t a = 1, b = 0;
  for (const std::uint8_t v : ones) {
    a = (a + v) % 65521;
    b = (b + a) % 65521;
  }
  EXPECT_EQ(arkin::png::adler32(1, ones.data(), ones.size()), static_cast<std::uint32_t>((b << 16) | a));
}

TEST(PngWriter, FrameReadsBackThroughStoredBlocksWithoutHeap) {
  // 200 x 120: 72,120 bytes of image data, two stored blocks with a row straddling them.
  constexpr int kW = 200, kH = 120;
  static arkin::Rgb8 pixels[kW * kH];
  for (int i = 0; i < kW * kH; ++i) {
    pixels[i] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8), static_cast<std::uint8_t>(i * 7)};
  }
  const arkin::ImageView<const arkin::Rgb8> image(pixels, kW, kH);
  static std::uint8_t row[1 + 3 * kW];
  MemorySink out;
  out.bytes.reserve(arkin::png::encoded_size(kW, kH));
  bool ok = false;
  {
    arkin::heap_guard::Scope guard;
    ok = arkin::png::write_rgb(image, row, sizeof(row), out);
    EXPECT_EQ(guard.allocations(), 0u);
  }
  ASSERT_TRUE(ok);
  EXPECT_EQ(out.bytes.size(), arkin::png::encoded_size(kW, kH));
  const Decoded d = read_stored_png(out.bytes);
  ASSERT_TRUE(d.ok);
  ASSERT_EQ(d.width, kW);
  ASSERT_EQ(d.height, kH);
  ASSERT_EQ(d.raw.size(), static_cast<std::size_t>(kH) * (1 + 3 * kW));
  for (int y = 0; y < kH; ++y) {
    const std::uint8_t* r = &d.raw[static_cast<std::size_t>(y) * (1 + 3 * kW)];
    ASSERT_EQ(r[0], 0);
    for (int x = 0; x < kW; ++x) {
      const arkin::Rgb8& p = pixels[y * kW + x];
      ASSERT_EQ(r[1 + 3 * x], p.r);
      ASSERT_EQ(r[2 + 3 * x], p.g);
      ASSERT_EQ(r[3 + 3 * x], p.b);
    }
  }
#if ARKIN_TEST_WITH_OPENCV
  const cv::Mat decoded = cv::imdecode(out.bytes, cv::IMREAD_COLOR);
  ASSERT_EQ(decoded.cols, kW);
  ASSERT_EQ(decoded.rows, kH);
  const cv::Vec3b bgr = decoded.at<cv::Vec3b>(57, 133);
  const arkin::Rgb8& p = pixels[57 * kW + 133];
  EXPECT_EQ(bgr[2], p.r);
  EXPECT_EQ(bgr[1], p.g);
  EXPECT_EQ(bgr[0], p.b);
#endif
}

TEST(PngWriter, RefusesEmptyImagesAndShortRowBuffers) {
  arkin::Rgb8 pixels[4] = {};
  std::uint8_t row[4] = {};
  MemorySink out;
  EXPECT_FALSE(arkin::png::write_rgb(arkin::ImageView<const arkin::Rgb8>(pixels, 2, 2), row, 4, out));
  EXPECT_FALSE(arkin::png::write_rgb(arkin::ImageView<const arkin::Rgb8>(), row, 4, out));
  EXPECT_TRUE(out.bytes.empty());
  EXPECT_EQ(arkin::png::encoded_size(0, 5), 0u);
}

std::vector<std::uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(CoreSinks, PngAndHashSinksWriteEveryNthFrameAndOneHashPerFrame) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "arkin_core_sinks_test";
  std::filesystem::remove_all(dir);
  arkin::Rgb8 pixels[6 * 4] = {};
  pixels[5] = {1, 2, 3};
  const arkin::ImageView<const arkin::Rgb8> a(pixels, 6, 4);
  auto png = arkin::hal::open_core_sink("png:" + (dir / "f_%03d.png").string() + ":2", 6, 4);
  auto hash = arkin::hal::open_core_sink("hash:" + (dir / "hashes.txt").string(), 6, 4);
  ASSERT_TRUE(png.sink) << png.error;
  ASSERT_TRUE(hash.sink) << hash.error;
  for (std::uint64_t seq = 1; seq <= 3; ++seq) {
    ASSERT_TRUE(png.sink->write(a, seq).is_ok());
    ASSERT_TRUE(hash.sink->write(a, seq).is_ok());
  }
  hash.sink->close();
  EXPECT_EQ(png.sink->frames_written(), 2u);  // frames 1 and 3
  EXPECT_TRUE(read_stored_png(read_all((dir / "f_001.png").string())).ok);
  EXPECT_TRUE(read_stored_png(read_all((dir / "f_003.png").string())).ok);
  EXPECT_FALSE(std::filesystem::exists(dir / "f_002.png"));
  char expected[64];
  std::snprintf(expected, sizeof(expected), "%016llx", static_cast<unsigned long long>(arkin::hal::frame_hash(a)));
  const std::vector<std::uint8_t> text = read_all((dir / "hashes.txt").string());
  const std::string s(text.begin(), text.end());
  EXPECT_EQ(
      s, "frame 1 hash " + std::string(expected) + "\nframe 2 hash " + expected + "\nframe 3 hash " + expected + "\n");
  std::filesystem::remove_all(dir);
}

TEST(CoreSinks, FrameHashSeesOnePixelAndTheSize) {
  arkin::Rgb8 pixels[6 * 4] = {};
  const std::uint64_t zero = arkin::hal::frame_hash(arkin::ImageView<const arkin::Rgb8>(pixels, 6, 4));
  EXPECT_NE(zero, arkin::hal::frame_hash(arkin::ImageView<const arkin::Rgb8>(pixels, 4, 6)));
  pixels[23].b = 1;
  EXPECT_NE(zero, arkin::hal::frame_hash(arkin::ImageView<const arkin::Rgb8>(pixels, 6, 4)));
}

TEST(CoreSinks, BadDescriptionsAreNamed) {
  EXPECT_EQ(arkin::hal::open_core_sink("hash:", 4, 4).error, "sink \"hash:\": expected hash:PATH");
  EXPECT_NE(arkin::hal::open_core_sink("png:nopattern.png", 4, 4).error.find("%d-style field"), std::string::npos);
  EXPECT_EQ(arkin::hal::open_core_sink("gif:x", 4, 4).error,
            "sink \"gif:x\": unknown kind \"gif\" (expected none, mp4, png, window, fb or hash)");
}

}  // namespace
