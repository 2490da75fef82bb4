// The OpenCV-backed sinks (video file, PNG sequence, window) and the sink factory of the host build; the core
// sinks (none, fb, hash) come from hal/sink/core_sinks.cpp.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "base/output_path.hpp"
#include "hal/sink/frame_sink.hpp"
#include "hal/sink/framebuffer_sink.hpp"

namespace arkin::hal {

namespace {

cv::Mat as_bgr(ImageView<const Rgb8> frame, cv::Mat& scratch) {
  const cv::Mat rgb(frame.height(), frame.width(), CV_8UC3, const_cast<Rgb8*>(frame.data()),
                    static_cast<std::size_t>(frame.stride()) * 3);
  cv::cvtColor(rgb, scratch, cv::COLOR_RGB2BGR);
  return scratch;
}

class VideoFileSink final : public FrameSink {
 public:
  // cv::VideoWriter cannot be moved, so the sink opens its own; see is_open().
  VideoFileSink(std::string path, double fps, cv::Size size) : path_(std::move(path)), size_(size) {
    writer_.open(path_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, size_, true);
  }
  [[nodiscard]] bool is_open() const { return writer_.isOpened(); }
  ~VideoFileSink() override { VideoFileSink::close(); }
  Status write(ImageView<const Rgb8> frame, std::uint64_t /*sequence*/) override {
    if (frame.width() != size_.width || frame.height() != size_.height) {
      return {StatusCode::kInvalidArgument, "frame size differs from the video's"};
    }
    writer_.write(as_bgr(frame, scratch_));
    ++frames_written_;
    return Status::ok();
  }
  void close() override { writer_.release(); }
  [[nodiscard]] std::string describe() const override { return "mp4:" + path_; }

 private:
  std::string path_;
  cv::VideoWriter writer_;
  cv::Size size_;
  cv::Mat scratch_;
};

class PngSequenceSink final : public FrameSink {
 public:
  PngSequenceSink(std::string pattern, std::uint64_t every) : pattern_(std::move(pattern)), every_(every) {}
  Status write(ImageView<const Rgb8> frame, std::uint64_t sequence) override {
    if ((sequence - 1) % every_ != 0) {
      return Status::ok();
    }
    char name[4096];
    std::snprintf(name, sizeof(name), pattern_.c_str(), static_cast<unsigned long long>(sequence));
    if (!cv::imwrite(name, as_bgr(frame, scratch_))) {
      return {StatusCode::kIoError, "PNG not written"};
    }
    ++frames_written_;
    return Status::ok();
  }
  [[nodiscard]] std::string describe() const override { return "png:" + pattern_ + " every " + std::to_string(every_); }

 private:
  std::string pattern_;
  std::uint64_t every_;
  cv::Mat scratch_;
};

class WindowSink final : public FrameSink {
 public:
  explicit WindowSink(std::string title) : title_(std::move(title)) { cv::namedWindow(title_, cv::WINDOW_AUTOSIZE); }
  ~WindowSink() override { WindowSink::close(); }
  Status write(ImageView<const Rgb8> frame, std::uint64_t /*sequence*/) override {
    cv::imshow(title_, as_bgr(frame, scratch_));
    cv::waitKey(1);
    ++frames_written_;
    return Status::ok();
  }
  void close() override {
    if (!closed_) {
      cv::destroyWindow(title_);
      closed_ = true;
    }
  }
  [[nodiscard]] std::string describe() const override { return "window:" + title_; }

 private:
  std::string title_;
  cv::Mat scratch_;
  bool closed_ = false;
};

}  // namespace

SinkOpenResult open_sink(const std::string& description, int width, int height) {
  const std::size_t colon = description.find(':');
  const std::string kind = description.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : description.substr(colon + 1);
  if (kind == "mp4") {
    std::string path;
    double fps = 30.0;
    split_sink_number(rest, path, fps);
    if (path.empty() || fps <= 0.0 || fps > 1000.0) {
      return {nullptr, "sink \"" + description + "\": expected mp4:PATH[:FPS] with 0 < FPS <= 1000"};
    }
    if (std::string error = prepare_output_file(path, "the video"); !error.empty()) return {nullptr, error};
    auto sink = std::make_unique<VideoFileSink>(path, fps, cv::Size(width, height));
    if (!sink->is_open()) {
      return {nullptr, path + ": cannot open for video writing"};
    }
    return {std::move(sink), ""};
  }
  if (kind == "png") {
    std::string pattern;
    std::uint64_t every = 1;
    if (std::string error = parse_png_sink(description, pattern, every); !error.empty()) return {nullptr, error};
    return {std::make_unique<PngSequenceSink>(pattern, every), ""};
  }
  if (kind == "window") {
    if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
      return {nullptr, "sink \"window\": no display (DISPLAY is not set); use mp4:, png:, fb: or none"};
    }
    return {std::make_unique<WindowSink>(rest.empty() ? "arkin" : rest), ""};
  }
  return open_core_sink(description, width, height);
}

}  // namespace arkin::hal
