// The sinks of the realtime core (libc only): none, PNG through the small writer, the framebuffer, frame hashes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "base/output_path.hpp"
#include "hal/sink/frame_sink.hpp"
#include "hal/sink/framebuffer_sink.hpp"
#include "hal/sink/png_writer.hpp"

namespace arkin::hal {

Status NullSink::write(ImageView<const Rgb8> /*frame*/, std::uint64_t /*sequence*/) {
  ++frames_written_;
  return Status::ok();
}

std::uint64_t frame_hash(ImageView<const Rgb8> frame) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ull;
  const auto mix = [&h](std::uint8_t byte) {
    h ^= byte;
    h *= 0x100000001b3ull;
  };
  for (const int v : {frame.width(), frame.height()}) {
    for (int shift = 0; shift < 32; shift += 8) mix(static_cast<std::uint8_t>(static_cast<std::uint32_t>(v) >> shift));
  }
  for (int y = 0; y < frame.height(); ++y) {
    const Rgb8* p = frame.row(y);
    for (int x = 0; x < frame.width(); ++x) {
      mix(p[x].r);
      mix(p[x].g);
      mix(p[x].b);
    }
  }
  return h;
}

namespace {

// The PNG sequence through hal/sink/png_writer.hpp: the row buffer is sized at open, writing a frame does not
// allocate.
class StoredPngSink final : public FrameSink {
 public:
  StoredPngSink(std::string pattern, std::uint64_t every, int width)
      : pattern_(std::move(pattern)), every_(every), row_(1 + 3 * static_cast<std::size_t>(std::max(width, 1))) {}
  Status write(ImageView<const Rgb8> frame, std::uint64_t sequence) override {
    if ((sequence - 1) % every_ != 0) return Status::ok();
    char name[4096];
    std::snprintf(name, sizeof(name), pattern_.c_str(), static_cast<unsigned long long>(sequence));
    std::FILE* f = std::fopen(name, "wb");
    if (f == nullptr) return {StatusCode::kIoError, "PNG file cannot be created"};
    png::FileByteSink out(f);
    const bool written = png::write_rgb(frame, row_.data(), row_.size(), out);
    const bool closed = std::fclose(f) == 0;
    if (!written || !closed) return {StatusCode::kIoError, "PNG not written"};
    ++frames_written_;
    return Status::ok();
  }
  [[nodiscard]] std::string describe() const override { return "png:" + pattern_ + " every " + std::to_string(every_); }

 private:
  std::string pattern_;
  std::uint64_t every_;
  std::vector<std::uint8_t> row_;
};

class HashSink final : public FrameSink {
 public:
  HashSink(std::string path, std::FILE* file) : path_(std::move(path)), file_(file) {}
  ~HashSink() override { HashSink::close(); }
  HashSink(const HashSink&) = delete;
  HashSink& operator=(const HashSink&) = delete;
  Status write(ImageView<const Rgb8> frame, std::uint64_t sequence) override {
    if (file_ == nullptr) return {StatusCode::kIoError, "hash file closed"};
    if (std::fprintf(file_, "frame %llu hash %016llx\n", static_cast<unsigned long long>(sequence),
                     static_cast<unsigned long long>(frame_hash(frame))) < 0) {
      return {StatusCode::kIoError, "hash line not written"};
    }
    ++frames_written_;
    return Status::ok();
  }
  void close() override {
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
  }
  [[nodiscard]] std::string describe() const override { return "hash:" + path_; }

 private:
  std::string path_;
  std::FILE* file_;
};

}  // namespace

// "kind:rest" -> {kind, rest}; rest's last ":N" is an optional number.
bool split_sink_number(const std::string& rest, std::string& head, double& number) {
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos) {
    head = rest;
    return false;
  }
  char* end = nullptr;
  const std::string tail = rest.substr(colon + 1);
  const double value = std::strtod(tail.c_str(), &end);
  if (tail.empty() || end == nullptr || *end != '\0') {
    head = rest;
    return false;
  }
  head = rest.substr(0, colon);
  number = value;
  return true;
}

std::string parse_png_sink(const std::string& description, std::string& pattern, std::uint64_t& every) {
  const std::size_t colon = description.find(':');
  const std::string rest = colon == std::string::npos ? "" : description.substr(colon + 1);
  double n = 1.0;
  split_sink_number(rest, pattern, n);
  if (pattern.find('%') == std::string::npos) {
    return "sink \"" + description + "\": expected png:PATTERN[:EVERY], PATTERN with a %d-style field";
  }
  if (!(n >= 1.0) || n != std::floor(n) || n > 1e9) {
    return "sink \"" + description + "\": EVERY must be a whole number of frames, at least 1";
  }
  every = static_cast<std::uint64_t>(n);
  const std::string folder = std::filesystem::path(pattern).parent_path().string();
  return prepare_output_folder(folder, "the PNG frames");
}

SinkOpenResult open_core_sink(const std::string& description, int width, int /*height*/) {
  const std::size_t colon = description.find(':');
  const std::string kind = description.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : description.substr(colon + 1);
  if (kind == "none") return {std::make_unique<NullSink>(), ""};
  if (kind == "png") {
    std::string pattern;
    std::uint64_t every = 1;
    if (std::string error = parse_png_sink(description, pattern, every); !error.empty()) return {nullptr, error};
    return {std::make_unique<StoredPngSink>(pattern, every, width), ""};
  }
  if (kind == "fb") return FramebufferSink::open_device(rest.empty() ? "/dev/fb0" : rest);
  if (kind == "hash") {
    if (rest.empty()) return {nullptr, "sink \"" + description + "\": expected hash:PATH"};
    if (std::string error = prepare_output_file(rest, "the frame hashes"); !error.empty()) return {nullptr, error};
    std::FILE* f = std::fopen(rest.c_str(), "w");
    if (f == nullptr) return {nullptr, rest + ": cannot write the frame hashes"};
    return {std::make_unique<HashSink>(rest, f), ""};
  }
  return {nullptr,
          "sink \"" + description + "\": unknown kind \"" + kind + "\" (expected none, mp4, png, window, fb or hash)"};
}

}  // namespace arkin::hal
