// FramebufferSink: draws frames onto a Linux framebuffer (/dev/fbN) for a board's screen, without X.
// Frames are centred, and shrunk by an integer factor when the screen is smaller. RGB565, RGB888 and
// XRGB8888 layouts, as reported by FBIOGET_VSCREENINFO.
#pragma once

#include <cstdint>
#include <string>

#include "hal/sink/frame_sink.hpp"

namespace arkin::hal {

struct FramebufferGeometry {
  int width = 0;
  int height = 0;
  int bits_per_pixel = 32;
  int line_bytes = 0;   // stride
  int red_offset = 16;  // bit offsets of the channels within a pixel
  int green_offset = 8;
  int blue_offset = 0;
};

class FramebufferSink final : public FrameSink {
 public:
  // Opens a framebuffer device and reads its geometry through ioctl.
  static SinkOpenResult open_device(const std::string& path);
  // A plain file of the given geometry (tests, and boards whose fb ioctl is unusable).
  static SinkOpenResult open_file(const std::string& path, const FramebufferGeometry& geometry);
  ~FramebufferSink() override;

  Status write(ImageView<const Rgb8> frame, std::uint64_t sequence) override;
  void close() override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] const FramebufferGeometry& geometry() const noexcept { return geometry_; }

 private:
  FramebufferSink(std::string path, int fd, FramebufferGeometry geometry, std::uint8_t* memory, std::size_t size);
  static SinkOpenResult map(const std::string& path, int fd, const FramebufferGeometry& geometry);

  std::string path_;
  int fd_ = -1;
  FramebufferGeometry geometry_;
  std::uint8_t* memory_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace arkin::hal
