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
//   "hash:PATH"                 one line per frame, "frame N hash HEX" (frame_hash below): compares runs on
//                               different machines or builds frame by frame without storing the images
// `width`/`height` are the frame size the sink will receive. The host build (arkin::hal_opencv) writes MP4, PNG
// and windows through OpenCV; the firmware build (no OpenCV, arkin::hal_sinks_firmware) writes PNG through
// hal/sink/png_writer.hpp and says "not in this build" for mp4 and window.
SinkOpenResult open_sink(const std::string& description, int width, int height);

// The sinks of the realtime core, libc only (hal/sink/core_sinks.cpp): none, png (hal/sink/png_writer.hpp), fb
// and hash; open_sink() hands them every kind it does not write itself. Unknown kinds: an error naming them.
SinkOpenResult open_core_sink(const std::string& description, int width, int height);

// "PATH:N" -> PATH and N when the text after the last colon is a number; else `head` is all of `rest`.
bool split_sink_number(const std::string& rest, std::string& head, double& number);

// "png:PATTERN[:EVERY]" checked: an error naming the description, or empty with `pattern` and `every` set.
std::string parse_png_sink(const std::string& description, std::string& pattern, std::uint64_t& every);

// FNV-1a (64 bit) over the frame's width, height and RGB bytes row by row: equal frames, equal hashes, on every
// machine. No heap, one pass.
[[nodiscard]] std::uint64_t frame_hash(ImageView<const Rgb8> frame) noexcept;

}  // namespace arkin::hal
