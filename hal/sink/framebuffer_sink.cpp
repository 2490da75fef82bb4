#include "hal/sink/framebuffer_sink.hpp"

#include <fcntl.h>
#include <linux/fb.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace arkin::hal {

FramebufferSink::FramebufferSink(std::string path, int fd, FramebufferGeometry geometry, std::uint8_t* memory,
                                 std::size_t size)
    : path_(std::move(path)), fd_(fd), geometry_(geometry), memory_(memory), size_(size) {}

FramebufferSink::~FramebufferSink() {
  FramebufferSink::close();
}

SinkOpenResult FramebufferSink::map(const std::string& path, int fd, const FramebufferGeometry& geometry) {
  SinkOpenResult result;
  const bool supported_depth =
      geometry.bits_per_pixel == 16 || geometry.bits_per_pixel == 24 || geometry.bits_per_pixel == 32;
  if (geometry.width <= 0 || geometry.height <= 0 || !supported_depth ||
      geometry.line_bytes < geometry.width * (geometry.bits_per_pixel / 8)) {
    result.error = path + ": unsupported framebuffer geometry " + std::to_string(geometry.width) + "x" +
                   std::to_string(geometry.height) + " at " + std::to_string(geometry.bits_per_pixel) +
                   " bpp, stride " + std::to_string(geometry.line_bytes);
    ::close(fd);
    return result;
  }
  const std::size_t size = static_cast<std::size_t>(geometry.line_bytes) * static_cast<std::size_t>(geometry.height);
  void* memory = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (memory == MAP_FAILED) {
    result.error = path + ": mmap failed: " + std::strerror(errno);
    ::close(fd);
    return result;
  }
  result.sink.reset(new FramebufferSink(path, fd, geometry, static_cast<std::uint8_t*>(memory), size));
  return result;
}

SinkOpenResult FramebufferSink::open_device(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    return {nullptr, path + ": cannot open framebuffer: " + std::strerror(errno)};
  }
  fb_var_screeninfo var{};
  fb_fix_screeninfo fix{};
  if (ioctl(fd, FBIOGET_VSCREENINFO, &var) < 0 || ioctl(fd, FBIOGET_FSCREENINFO, &fix) < 0) {
    ::close(fd);
    return {nullptr, path + ": not a framebuffer device (FBIOGET_VSCREENINFO failed)"};
  }
  FramebufferGeometry geometry;
  geometry.width = static_cast<int>(var.xres);
  geometry.height = static_cast<int>(var.yres);
  geometry.bits_per_pixel = static_cast<int>(var.bits_per_pixel);
  geometry.line_bytes = static_cast<int>(fix.line_length);
  geometry.red_offset = static_cast<int>(var.red.offset);
  geometry.green_offset = static_cast<int>(var.green.offset);
  geometry.blue_offset = static_cast<int>(var.blue.offset);
  return map(path, fd, geometry);
}

SinkOpenResult FramebufferSink::open_file(const std::string& path, const FramebufferGeometry& geometry) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    return {nullptr, path + ": cannot open: " + std::strerror(errno)};
  }
  const off_t size = static_cast<off_t>(geometry.line_bytes) * geometry.height;
  if (size > 0 && ftruncate(fd, size) < 0) {
    ::close(fd);
    return {nullptr, path + ": cannot size the file: " + std::strerror(errno)};
  }
  return map(path, fd, geometry);
}

void FramebufferSink::close() {
  if (memory_ != nullptr) {
    munmap(memory_, size_);
    memory_ = nullptr;
  }
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

std::string FramebufferSink::describe() const {
  return "fb:" + path_ + " (" + std::to_string(geometry_.width) + "x" + std::to_string(geometry_.height) + ", " +
         std::to_string(geometry_.bits_per_pixel) + " bpp)";
}

Status FramebufferSink::write(ImageView<const Rgb8> frame, std::uint64_t /*sequence*/) {
  if (memory_ == nullptr) {
    return {StatusCode::kUnavailable, "framebuffer closed"};
  }
  if (frame.empty()) {
    return {StatusCode::kInvalidArgument, "empty frame"};
  }
  const FramebufferGeometry& g = geometry_;
  // Integer shrink factor so the whole frame fits; centred.
  int shrink = 1;
  while (frame.width() / shrink > g.width || frame.height() / shrink > g.height) {
    ++shrink;
  }
  const int out_w = frame.width() / shrink;
  const int out_h = frame.height() / shrink;
  const int x0 = (g.width - out_w) / 2;
  const int y0 = (g.height - out_h) / 2;
  const int bytes = g.bits_per_pixel / 8;
  for (int y = 0; y < out_h; ++y) {
    const Rgb8* in = frame.row(y * shrink);
    std::uint8_t* out =
        memory_ + static_cast<std::size_t>(y0 + y) * g.line_bytes + static_cast<std::size_t>(x0) * bytes;
    for (int x = 0; x < out_w; ++x, out += bytes) {
      const Rgb8 p = in[static_cast<std::ptrdiff_t>(x) * shrink];
      if (bytes == 2) {
        // RGB565 with the offsets the driver reports (normally r 11, g 5, b 0).
        const std::uint16_t v = static_cast<std::uint16_t>(
            ((p.r >> 3) << g.red_offset) | ((p.g >> 2) << g.green_offset) | ((p.b >> 3) << g.blue_offset));
        std::memcpy(out, &v, 2);
      } else {
        const std::uint32_t v = (std::uint32_t{p.r} << g.red_offset) | (std::uint32_t{p.g} << g.green_offset) |
                                (std::uint32_t{p.b} << g.blue_offset);
        std::memcpy(out, &v, static_cast<std::size_t>(bytes));  // little-endian: low bytes first
      }
    }
  }
  ++frames_written_;
  return Status::ok();
}

}  // namespace arkin::hal
