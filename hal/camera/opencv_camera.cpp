#include "hal/camera/opencv_camera.hpp"

#include <cstring>
#include <filesystem>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "base/clock.hpp"
#include "hal/camera/image_file.hpp"

namespace arkin::hal {

struct OpenCvCamera::State {
  cv::VideoCapture capture;
  std::vector<std::string> files;  // image list mode when non-empty
  std::size_t next_file = 0;
  std::uint64_t sequence = 0;
  cv::Mat bgr;
};

OpenCvCamera::OpenCvCamera() : state_(std::make_unique<State>()) {}
OpenCvCamera::~OpenCvCamera() = default;

CameraOpenResult OpenCvCamera::open(const std::string& source, int width, int height) {
  *state_ = State{};  // a failed open leaves nothing readable from an earlier one
  CameraOpenResult result;
  const bool is_device = source.rfind("/dev/video", 0) == 0;
  if (!is_device && source.find('%') == std::string::npos && !std::filesystem::exists(source)) {
    result.error = source + ": no such file";
    return result;
  }
  // A printf pattern goes straight to OpenCV's image-sequence reader: with CAP_ANY a pattern that matches
  // nothing falls through FFmpeg and GStreamer, which probe USB devices and leak.
  const bool is_pattern = !is_device && source.find('%') != std::string::npos;
  const int api = is_device ? cv::CAP_V4L2 : is_pattern ? cv::CAP_IMAGES : cv::CAP_ANY;
  // A sequence ends at the first missing file, which OpenCV logs as a warning ("can't open/read file"): the
  // normal end of a recording, reported as kNotFound by read(). Only errors are logged from here on.
  if (is_pattern) cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  if (!state_->capture.open(source, api)) {
    result.error = source + (is_device ? ": cannot open the V4L2 device" : ": cannot open as video or image sequence");
    return result;
  }
  if (is_device && width > 0 && height > 0) {
    state_->capture.set(cv::CAP_PROP_FRAME_WIDTH, width);
    state_->capture.set(cv::CAP_PROP_FRAME_HEIGHT, height);
  }
  result.width = static_cast<int>(state_->capture.get(cv::CAP_PROP_FRAME_WIDTH));
  result.height = static_cast<int>(state_->capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  result.fps = state_->capture.get(cv::CAP_PROP_FPS);
  if (!limits::frame_fits(result.width, result.height)) {
    result.error = source + ": frames of " + std::to_string(result.width) + "x" + std::to_string(result.height) +
                   " exceed the capacity " + std::to_string(limits::kMaxFrameWidth) + "x" +
                   std::to_string(limits::kMaxFrameHeight) + " (either orientation)";
    state_->capture.release();
    return result;
  }
  result.ok = true;
  return result;
}

CameraOpenResult OpenCvCamera::open_images(std::vector<std::string> files) {
  *state_ = State{};  // a failed open leaves nothing readable from an earlier one
  CameraOpenResult result;
  if (files.empty()) {
    result.error = "no image files given";
    return result;
  }
  for (const std::string& file : files) {
    if (!std::filesystem::exists(file)) {
      result.error = file + ": no such file";
      return result;
    }
  }
  std::string problem;
  const cv::Mat first = read_image(files.front(), cv::IMREAD_COLOR, problem);
  if (first.empty()) {
    result.error = problem;
    return result;
  }
  result.width = first.cols;
  result.height = first.rows;
  if (!limits::frame_fits(result.width, result.height)) {
    result.error = files.front() + ": " + std::to_string(result.width) + "x" + std::to_string(result.height) +
                   " exceeds the frame capacity " + std::to_string(limits::kMaxFrameWidth) + "x" +
                   std::to_string(limits::kMaxFrameHeight) + " (either orientation)";
    return result;
  }
  state_->files = std::move(files);
  state_->next_file = 0;
  result.ok = true;
  return result;
}

Status OpenCvCamera::read(CameraFrame& frame) {
  State& s = *state_;
  if (!s.files.empty()) {
    if (s.next_file >= s.files.size()) {
      return {StatusCode::kNotFound, "end of the image list"};
    }
    s.bgr = cv::imread(s.files[s.next_file++], cv::IMREAD_COLOR);
    if (s.bgr.empty()) {
      return {StatusCode::kIoError, "image not readable"};
    }
  } else {
    if (!s.capture.isOpened()) {
      return {StatusCode::kUnavailable, "camera not open"};
    }
    if (!s.capture.read(s.bgr) || s.bgr.empty()) {
      return {StatusCode::kNotFound, "end of stream or device error"};
    }
  }
  const std::int64_t now = monotonic_ns();
  if (s.bgr.channels() == 1) {
    cv::cvtColor(s.bgr, s.bgr, cv::COLOR_GRAY2BGR);
  }
  if (!frame.rgb.reshape(s.bgr.cols, s.bgr.rows)) {
    return {StatusCode::kCapacityExceeded, "frame larger than the static frame capacity"};
  }
  // Straight into the static frame: cvtColor writes into a Mat header over our storage.
  const ImageView<Rgb8> rgb = frame.rgb.view();
  cv::Mat target(rgb.height(), rgb.width(), CV_8UC3, rgb.data(), static_cast<std::size_t>(rgb.stride()) * 3);
  cv::cvtColor(s.bgr, target, cv::COLOR_BGR2RGB);
  update_gray(frame);
  frame.capture_ns = now;
  frame.sequence = ++s.sequence;
  return Status::ok();
}

}  // namespace arkin::hal
