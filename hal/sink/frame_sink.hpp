// Frame sinks: where rendered frames go (MP4 file, PNG every N frames, a live window, the Linux
// framebuffer of a board's screen, or nowhere). They run on the sink thread, never on the frame loop.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "base/image_view.hpp"
#include "base/status.hpp"

namespace arkin::hal {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Takes one frame (RGB). `sequence` numbers frames from 1.
  virtual Status write(ImageView<const Rgb8> frame, std::uint64_t sequence) = 0;
  // Flushes and closes (also done by the destructor).
  virtual void close() {}
  [[nodiscard]] virtual std::string describe() const = 0;
  [[nodiscard]] std::uint64_t frames_written() const noexcept { return frames_written_; }

 protected:
  std::uint64_t frames_written_ = 0;
};

// Discards frames (still counts them).
class NullSink final : public FrameSink {
 public:
  Status write(ImageView<const Rgb8> frame, std::uint64_t sequence) override;
  [[nodiscard]] std::string describe() const override { return "none"; }
};

struct SinkOpenResult {
  std::unique_ptr<FrameSink> sink;
  std::string error;  // non-empty when sink is null
};

// Opens a sink from its description:
//   "none"
//   "mp4:PATH[:FPS]"            video file through OpenCV's VideoWriter (mp4v), default 30 fps
//   "png:PATTERN[:EVERY]"       e.g. "png:out/frame_%05d.png:30" writes frames 1, 31, 61, ...
//   "window[:TITLE]"            a live HighGUI window (needs a display: DISPLAY or WAYLAND_DISPLAY)
//   "fb:/dev/fbN"               the Linux framebuffer, scaled to fit, 16/24/32 bpp
// `width`/`height` are the frame size the sink will receive.
SinkOpenResult open_sink(const std::string& description, int width, int height);

}  // namespace arkin::hal
