#include "hal/camera/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "base/clock.hpp"

namespace arkin::hal {

namespace {

int xioctl(int fd, unsigned long request, void* arg) noexcept {
  int r = 0;
  do {
    r = ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

CameraOpenResult failure(const std::string& device, const std::string& what) {
  CameraOpenResult r;
  r.error = device + ": " + what + (errno != 0 ? std::string(" (") + std::strerror(errno) + ")" : std::string());
  return r;
}

// Asks for `fourcc` at width x height (0: keep the current size); true when the driver took the format.
bool try_format(int fd, std::uint32_t fourcc, int width, int height, v4l2_format& out) {
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd, VIDIOC_G_FMT, &fmt) != 0) return false;
  if (width > 0 && height > 0) {
    fmt.fmt.pix.width = static_cast<std::uint32_t>(width);
    fmt.fmt.pix.height = static_cast<std::uint32_t>(height);
  }
  fmt.fmt.pix.pixelformat = fourcc;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd, VIDIOC_S_FMT, &fmt) != 0) return false;
  out = fmt;
  return fmt.fmt.pix.pixelformat == fourcc;
}

}  // namespace

V4l2Camera::~V4l2Camera() {
  close();
}

void V4l2Camera::close() noexcept {
  if (fd_ < 0) return;
  if (streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (int i = 0; i < buffer_count_; ++i) {
    Mapping& m = buffers_[static_cast<std::size_t>(i)];
    if (m.start != nullptr && m.start != MAP_FAILED) munmap(m.start, m.length);
    m = {};
  }
  buffer_count_ = 0;
  ::close(fd_);
  fd_ = -1;
}

CameraOpenResult V4l2Camera::open(const std::string& device, int width, int height) {
  close();
  errno = 0;
  fd_ = ::open(device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return failure(device, "cannot open the camera");
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0) {
    CameraOpenResult r = failure(device, "not a V4L2 device");
    close();
    return r;
  }
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  errno = 0;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
    close();
    return failure(device, "no video capture with streaming I/O");
  }
  v4l2_format fmt{};
  if (try_format(fd_, V4L2_PIX_FMT_YUYV, width, height, fmt)) {
    format_ = PixelFormat::kYuyv;
  } else if (try_format(fd_, V4L2_PIX_FMT_GREY, width, height, fmt)) {
    format_ = PixelFormat::kGrey;
  } else {
    errno = 0;
    close();
    return failure(device, "offers neither YUYV nor GREY frames (MJPEG-only cameras are not supported here)");
  }
  width_ = static_cast<int>(fmt.fmt.pix.width);
  height_ = static_cast<int>(fmt.fmt.pix.height);
  stride_ = fmt.fmt.pix.bytesperline != 0 ? fmt.fmt.pix.bytesperline : packed_row_bytes(format_, width_);
  errno = 0;
  if (!arkin::limits::frame_fits(width_, height_)) {
    close();
    return failure(device, "gives " + std::to_string(width_) + "x" + std::to_string(height_) +
                               " frames, larger than the frame buffers");
  }

  v4l2_requestbuffers req{};
  req.count = arkin::limits::kV4l2Buffers;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) != 0 || req.count < 2) {
    CameraOpenResult r = failure(device, "no mmap streaming buffers");
    close();
    return r;
  }
  buffer_count_ = static_cast<int>(std::min<std::uint32_t>(req.count, arkin::limits::kV4l2Buffers));
  for (int i = 0; i < buffer_count_; ++i) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = static_cast<std::uint32_t>(i);
    if (xioctl(fd_, VIDIOC_QUERYBUF, &buf) != 0) {
      CameraOpenResult r = failure(device, "cannot query a capture buffer");
      close();
      return r;
    }
    Mapping& m = buffers_[static_cast<std::size_t>(i)];
    m.length = buf.length;
    m.start = mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (m.start == MAP_FAILED) {
      m.start = nullptr;
      CameraOpenResult r = failure(device, "cannot map a capture buffer");
      close();
      return r;
    }
    if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0) {
      CameraOpenResult r = failure(device, "cannot queue a capture buffer");
      close();
      return r;
    }
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0) {
    CameraOpenResult r = failure(device, "cannot start streaming");
    close();
    return r;
  }
  streaming_ = true;
  CameraOpenResult r;
  r.ok = true;
  r.width = width_;
  r.height = height_;
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator != 0) {
    r.fps = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
            static_cast<double>(parm.parm.capture.timeperframe.numerator);
  }
  return r;
}

Status V4l2Camera::read(CameraFrame& frame) {
  if (!streaming_) return {StatusCode::kUnavailable, "camera not open"};
  pollfd p{fd_, POLLIN, 0};
  int ready = 0;
  do {
    ready = poll(&p, 1, 2000);
  } while (ready < 0 && errno == EINTR);
  if (ready == 0) return {StatusCode::kTimeout, "no frame from the camera within 2 s"};
  if (ready < 0) return {StatusCode::kIoError, "poll on the camera failed"};
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_DQBUF, &buf) != 0) {
    return errno == EAGAIN ? Status{StatusCode::kTimeout, "no frame ready"}
                           : Status{StatusCode::kIoError, "cannot dequeue a camera frame"};
  }
  const std::int64_t now = monotonic_ns();
  Status converted{StatusCode::kIoError, "the camera returned an unknown buffer"};
  if (buf.index < static_cast<std::uint32_t>(buffer_count_)) {
    const Mapping& m = buffers_[buf.index];
    const std::size_t used = buf.bytesused != 0 ? std::min<std::size_t>(buf.bytesused, m.length) : m.length;
    converted =
        convert_to_frame(format_, static_cast<const std::uint8_t*>(m.start), used, width_, height_, stride_, frame);
  }
  if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0 && converted) {
    converted = {StatusCode::kIoError, "cannot queue a camera buffer again"};
  }
  if (converted) {
    frame.capture_ns = now;
    frame.sequence = ++sequence_;
  }
  return converted;
}

}  // namespace arkin::hal
