#include "vision/pattern_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "base/printable.hpp"

namespace arkin::vision {
namespace {

constexpr int kSide = limits::kPatternSide;
constexpr int kMaxFileSide = 64;
constexpr std::size_t kMaxValues = std::size_t{12} * kMaxFileSide * kMaxFileSide;

}  // namespace

bool parse_patt(std::string_view text, const std::string& display_name, std::string_view pattern_name, PatternSet* set,
                std::string* error) {
  std::vector<int> values;
  values.reserve(std::size_t{12} * kPatternSamples);
  int line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const char ch = text[i];
    if (ch == '\n') ++line;
    if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n') {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < text.size() && text[end] != ' ' && text[end] != '\t' && text[end] != '\r' && text[end] != '\n') {
      ++end;
    }
    const std::string_view token = text.substr(i, end - i);
    int value = 0;
    bool digits = token.size() <= 4;
    for (char d : token) digits = digits && d >= '0' && d <= '9';
    if (!digits) {
      *error = display_name + ":" + std::to_string(line) + ": '" + printable(token, 16) + "' is not an integer 0..255" +
               (token.find('\0') != std::string_view::npos ? " (a binary file? .patt files are text)" : "");
      return false;
    }
    for (char d : token) value = 10 * value + (d - '0');
    if (value > 255) {
      *error = display_name + ":" + std::to_string(line) + ": value " + std::to_string(value) + " outside 0..255";
      return false;
    }
    if (values.size() == kMaxValues) {
      *error = display_name + ":" + std::to_string(line) + ": more values than a 64 x 64 pattern holds (" +
               std::to_string(kMaxValues) + ")";
      return false;
    }
    values.push_back(value);
    i = end;
  }
  int side = 0;
  for (int s = kSide; s <= kMaxFileSide; s += kSide) {
    if (values.size() == std::size_t{12} * static_cast<std::size_t>(s * s)) side = s;
  }
  if (side == 0) {
    *error = display_name + ": " + std::to_string(values.size()) +
             " values; a .patt file holds 4 orientations x 3 colours x side x side of them (side 16, 32, 48 or 64: " +
             "3072, 12288, 27648 or 49152)";
    return false;
  }
  // Grey of each block, averaged down to kSide x kSide.
  const int factor = side / kSide;
  std::array<PatternGrid, 4> blocks{};
  for (int block = 0; block < 4; ++block) {
    const std::size_t base = static_cast<std::size_t>(block) * 3 * side * side;
    for (int r = 0; r < kSide; ++r) {
      for (int c = 0; c < kSide; ++c) {
        int sum = 0;
        for (int plane = 0; plane < 3; ++plane) {
          for (int y = r * factor; y < (r + 1) * factor; ++y) {
            for (int x = c * factor; x < (c + 1) * factor; ++x) {
              sum += values[base + static_cast<std::size_t>(plane * side * side + y * side + x)];
            }
          }
        }
        const int n = 3 * factor * factor;
        blocks[static_cast<std::size_t>(block)][pattern_index(r, c)] = static_cast<std::uint8_t>((sum + n / 2) / n);
      }
    }
  }
  // Block k is turned k quarter turns counter-clockwise, i.e. (4 - k) % 4 clockwise.
  std::array<PatternGrid, 4> views{};
  for (int k = 0; k < 4; ++k) views[static_cast<std::size_t>(k)] = blocks[static_cast<std::size_t>((4 - k) % 4)];
  if (const Status s = set->add(views, pattern_name); !s.is_ok()) {
    *error = display_name + ": " + s.message();
    return false;
  }
  return true;
}

bool load_patt_file(const std::string& path, PatternSet* set, std::string* error) {
  // A regular file of at most 1 MB (a 64 x 64 .patt is ~240 kB): a FIFO or a device is never read.
  std::error_code ec;
  const bool regular = std::filesystem::is_regular_file(path, ec);
  const std::uintmax_t size = regular ? std::filesystem::file_size(path, ec) : 0;
  if (!regular || ec) {
    *error = path + (std::filesystem::is_directory(path, ec) ? ": is a folder, expected a .patt file"
                     : std::filesystem::exists(path, ec)     ? ": not a regular file (a .patt file is text)"
                                                             : ": no such file");
    return false;
  }
  if (size > 1'000'000) {
    *error = path + ": larger than 1 MB; not a .patt file";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in || !in.read(text.data(), static_cast<std::streamsize>(size))) {
    *error = path + ": cannot open pattern file";
    return false;
  }
  return parse_patt(text, path, std::filesystem::path(path).stem().string(), set, error);
}

std::string format_patt(const PatternGrid& upright) {
  const std::array<PatternGrid, 4> clockwise = clockwise_turns(upright);
  std::string out;
  char number[8];
  for (int block = 0; block < 4; ++block) {
    const PatternGrid& grid = clockwise[static_cast<std::size_t>((4 - block) % 4)];
    for (int plane = 0; plane < 3; ++plane) {
      for (int r = 0; r < kSide; ++r) {
        for (int c = 0; c < kSide; ++c) {
          std::snprintf(number, sizeof number, "%4d", grid[pattern_index(r, c)]);
          out += number;
        }
        out += '\n';
      }
    }
    out += '\n';
  }
  return out;
}

PatternGrid pattern_from_image(ImageView<const Gray8> picture) {
  const int w = picture.width(), h = picture.height();
  // Share of source column x (row y) in output sample c (r): the overlap of [x, x + 1) with [c, c + 1) * w / kSide.
  auto overlap = [](int pixel, int sample, int size) {
    const double a = static_cast<double>(sample) * size / kSide, b = static_cast<double>(sample + 1) * size / kSide;
    return std::max(0.0, std::min<double>(pixel + 1, b) - std::max<double>(pixel, a));
  };
  PatternGrid out{};
  for (int r = 0; r < kSide; ++r) {
    const int y0 = r * h / kSide, y1 = std::min(h - 1, ((r + 1) * h + kSide - 1) / kSide);
    for (int c = 0; c < kSide; ++c) {
      const int x0 = c * w / kSide, x1 = std::min(w - 1, ((c + 1) * w + kSide - 1) / kSide);
      double sum = 0.0, weight = 0.0;
      for (int y = y0; y <= y1; ++y) {
        const double wy = overlap(y, r, h);
        for (int x = x0; x <= x1; ++x) {
          const double wxy = wy * overlap(x, c, w);
          sum += wxy * picture.at(x, y);
          weight += wxy;
        }
      }
      out[pattern_index(r, c)] = static_cast<std::uint8_t>(std::lround(weight > 0.0 ? sum / weight : 255.0));
    }
  }
  return out;
}

const MarkerFamily* resolve_family_spec(const std::string& spec, PatternSet* set, std::string* error) {
  constexpr std::string_view kPrefix = "patt:";
  if (spec.compare(0, kPrefix.size(), kPrefix) == 0) {
    std::size_t pos = kPrefix.size();
    while (pos <= spec.size()) {
      std::size_t comma = spec.find(',', pos);
      if (comma == std::string::npos) comma = spec.size();
      const std::string path = spec.substr(pos, comma - pos);
      if (path.empty()) {
        *error = "family '" + spec + "': expected patt:FILE[,FILE...]";
        return nullptr;
      }
      if (!load_patt_file(path, set, error)) return nullptr;
      pos = comma + 1;
    }
    return &set->family();
  }
  if (const MarkerFamily* family = find_family(spec)) return family;
  *error = "unknown family '" + spec + "' (known:";
  for (int i = 0; i < kGeneratedFamilyCount; ++i) *error += std::string(" ") + kGeneratedFamilies[i].name;
  *error += ", patt:FILE[,FILE...])";
  return nullptr;
}

}  // namespace arkin::vision
