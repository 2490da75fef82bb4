#include "render/stl_loader.hpp"

#include <Eigen/Geometry>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "render/primitives.hpp"

namespace arkin::render {
namespace {

// Corners with the same position (bit for bit) and normal (to 1e-6) are one vertex: flat faces triangulated into many
// facets share their corners, which STL itself repeats per facet.
struct CornerKey {
  std::uint32_t bits[6];
  bool operator==(const CornerKey& o) const { return std::memcmp(bits, o.bits, sizeof bits) == 0; }
};
struct CornerKeyHash {
  std::size_t operator()(const CornerKey& k) const {
    // FNV-1a in 64 bits, folded to size_t (32 bits on armhf, where the 64-bit basis did not fit: -Werror=overflow).
    std::uint64_t h = 1469598103934665603ull;
    for (const std::uint32_t b : k.bits) {
      h = (h ^ b) * 1099511628211ull;
    }
    return static_cast<std::size_t>(h ^ (h >> 32));
  }
};
using CornerIndex = std::unordered_map<CornerKey, std::uint32_t, CornerKeyHash>;

bool add_triangle(TriangleSoup& soup, CornerIndex& corners, const Eigen::Vector3f* p, const StlOptions& options) {
  const Eigen::Matrix3f R = options.T_body_file.R.cast<float>();
  const Eigen::Vector3f t = options.T_body_file.t.cast<float>();
  Eigen::Vector3f n = (p[1] - p[0]).cross(p[2] - p[0]);
  const float len = n.norm();
  n = R * (len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f(0, 0, 1));
  MeshTriangle triangle;
  for (int k = 0; k < 3; ++k) {
    MeshVertex v;
    const Eigen::Vector3f q = R * (p[k] * options.scale) + t;
    for (int a = 0; a < 3; ++a) {
      v.position[a] = q[a];
      if (!std::isfinite(v.position[a]) || std::abs(v.position[a]) > 1e9f) {
        return false;
      }
      v.normal[a] = n[a];
      v.color[a] = options.color[a];
    }
    // The normal quantised (2^-20): the two facets of a flat quad differ in its last bits depending on how
    // the compiler contracted the cross product.
    CornerKey key;
    std::memcpy(key.bits, v.position, 12);
    for (int a = 0; a < 3; ++a) {
      key.bits[3 + a] = static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(n[a] * 1048576.0f)));
    }
    const auto [it, inserted] = corners.try_emplace(key, static_cast<std::uint32_t>(soup.vertices.size()));
    if (inserted) {
      soup.vertices.push_back(v);
    }
    triangle.v[k] = it->second;
  }
  soup.triangles.push_back(triangle);
  return true;
}

LoadReport finish(TriangleSoup& soup, const std::string& name, MeshSetBuilder& builder, const StlOptions& options) {
  LoadReport report;
  Mesh mesh;
  mesh.body = options.body;
  mesh.solid = true;
  if (!builder.add_mesh(mesh, soup.vertices, soup.triangles)) {
    report.error = name + ": " + builder.error();
    return report;
  }
  report.ok = true;
  return report;
}

LoadReport load_binary(std::span<const std::uint8_t> bytes, const std::string& name, MeshSetBuilder& builder,
                       const StlOptions& options) {
  LoadReport report;
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);  // little-endian on every target we build for
  const std::uint64_t expected = 84 + std::uint64_t{count} * 50;
  if (expected != bytes.size()) {
    report.error = name + ": binary STL header says " + std::to_string(count) + " triangles (" +
                   std::to_string(expected) + " bytes) but the file has " + std::to_string(bytes.size()) +
                   " bytes (truncated?)";
    return report;
  }
  const std::size_t capacity = builder.capacity().max_triangles;
  if (builder.triangle_count() + count > capacity) {
    report.error = name + ": model too large: " + std::to_string(builder.triangle_count() + count) +
                   " triangles, capacity " + std::to_string(capacity);
    return report;
  }
  TriangleSoup soup;
  CornerIndex corners;
  corners.reserve(count);
  soup.vertices.reserve(count);
  soup.triangles.reserve(count);
  for (std::uint32_t t = 0; t < count; ++t) {
    const std::uint8_t* record = bytes.data() + 84 + std::size_t{t} * 50;
    float values[12];
    std::memcpy(values, record, sizeof values);
    Eigen::Vector3f p[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = Eigen::Vector3f(values[3 + 3 * k], values[4 + 3 * k], values[5 + 3 * k]);
    }
    if (!add_triangle(soup, corners, p, options)) {
      report.error = name + ": triangle " + std::to_string(t) + ": non-finite or absurd coordinate";
      return report;
    }
  }
  return finish(soup, name, builder, options);
}

class AsciiReader {
 public:
  explicit AsciiReader(std::string_view text) : text_(text) {}
  // Next whitespace-separated word; empty at the end.
  std::string_view word() {
    while (at_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[at_]))) {
      if (text_[at_] == '\n') {
        ++line_;
      }
      ++at_;
    }
    const std::size_t start = at_;
    while (at_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[at_]))) {
      ++at_;
    }
    return text_.substr(start, at_ - start);
  }
  void skip_line() {
    while (at_ < text_.size() && text_[at_] != '\n') {
      ++at_;
    }
  }
  bool number(float& out) {
    const std::string_view w = word();
    char buffer[64];
    if (w.empty() || w.size() >= sizeof buffer) {
      return false;
    }
    std::memcpy(buffer, w.data(), w.size());
    buffer[w.size()] = '\0';
    char* end = nullptr;
    const double v = std::strtod(buffer, &end);
    if (end != buffer + w.size() || !std::isfinite(v) || std::abs(v) > 1e12) {
      return false;
    }
    out = static_cast<float>(v);
    return true;
  }
  [[nodiscard]] int line() const { return line_; }

 private:
  std::string_view text_;
  std::size_t at_ = 0;
  int line_ = 1;
};

// Keywords in any case: the format writes them in lower case, some exporters in upper case (readers accept both).
bool is(std::string_view word, std::string_view keyword) {
  if (word.size() != keyword.size()) return false;
  for (std::size_t i = 0; i < word.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(word[i])) != keyword[i]) return false;
  }
  return true;
}

LoadReport load_ascii(std::string_view text, const std::string& name, MeshSetBuilder& builder,
                      const StlOptions& options) {
  LoadReport report;
  AsciiReader in(text);
  auto fail = [&](const std::string& problem) {
    report.error = name + ":" + std::to_string(in.line()) + ": " + problem;
    return report;
  };
  if (!is(in.word(), "solid")) {
    return fail("expected 'solid'");
  }
  in.skip_line();  // the solid's name
  TriangleSoup soup;
  CornerIndex corners;
  const std::size_t capacity = builder.capacity().max_triangles;
  for (;;) {
    const std::string_view w = in.word();
    if (is(w, "endsolid")) {
      // Exporters that write one solid per body (several CAD tools) put the next one after it.
      in.skip_line();
      const std::string_view next = in.word();
      if (next.empty()) break;
      if (!is(next, "solid")) return fail("expected 'solid' or the end of the file after 'endsolid'");
      in.skip_line();
      continue;
    }
    if (w.empty()) {
      return fail("unexpected end of file (truncated?), expected 'facet' or 'endsolid'");
    }
    if (!is(w, "facet")) {
      return fail("expected 'facet', got '" + std::string(w.substr(0, 32)) + "'");
    }
    float ignored;
    if (!is(in.word(), "normal") || !in.number(ignored) || !in.number(ignored) || !in.number(ignored)) {
      return fail("expected 'normal nx ny nz'");
    }
    if (!is(in.word(), "outer") || !is(in.word(), "loop")) {
      return fail("expected 'outer loop'");
    }
    Eigen::Vector3f p[3];
    for (auto& corner : p) {
      if (!is(in.word(), "vertex") || !in.number(corner.x()) || !in.number(corner.y()) || !in.number(corner.z())) {
        return fail("expected 'vertex x y z' with finite numbers");
      }
    }
    if (!is(in.word(), "endloop") || !is(in.word(), "endfacet")) {
      return fail("expected 'endloop endfacet' (only triangles are allowed)");
    }
    if (builder.triangle_count() + soup.triangles.size() + 1 > capacity) {
      return fail("model too large: more than " + std::to_string(capacity) + " triangles, capacity " +
                  std::to_string(capacity));
    }
    if (!add_triangle(soup, corners, p, options)) {
      return fail("coordinate out of range after scaling");
    }
  }
  return finish(soup, name, builder, options);
}

}  // namespace

LoadReport load_stl_bytes(std::span<const std::uint8_t> bytes, const std::string& display_name, MeshSetBuilder& builder,
                          const StlOptions& options) {
  if (!(options.scale > 0.0f) || !std::isfinite(options.scale)) {
    LoadReport report;
    report.error = display_name + ": scale must be a positive finite number";
    return report;
  }
  // Binary files may also start with "solid" (some exporters do that); the size check decides.
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (84 + std::uint64_t{count} * 50 == bytes.size()) {
      return load_binary(bytes, display_name, builder, options);
    }
  }
  std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  std::size_t first = 0;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) {
    ++first;
  }
  if (is(text.substr(first, 5), "solid")) {
    return load_ascii(text, display_name, builder, options);
  }
  if (bytes.size() >= 84) {
    return load_binary(bytes, display_name, builder, options);  // reports the size mismatch
  }
  LoadReport report;
  report.error = display_name + ": neither ASCII STL ('solid ...') nor binary STL (shorter than 84 bytes)";
  return report;
}

LoadReport load_stl_file(const std::string& path, MeshSetBuilder& builder, const StlOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    LoadReport report;
    report.error = path + ": is a folder, expected an STL file";
    return report;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    LoadReport report;
    report.error = path + ": cannot open file";
    return report;
  }
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return load_stl_bytes(bytes, path, builder, options);
}

}  // namespace arkin::render
