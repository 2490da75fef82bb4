#include "vision/calibration_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace arkin::vision {
namespace {

struct Entry {
  std::string value;  // scalar text, or the joined "[...]" flow sequence
  int line = 0;
};

// One top-level key: its own inline value and the nested "child: value" entries below it.
struct Node {
  Entry self;
  std::map<std::string, Entry> children;
};

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return {};
  const std::size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::string strip_comment(const std::string& s) {
  bool quoted = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '"') quoted = !quoted;
    if (s[i] == '#' && !quoted && (i == 0 || s[i - 1] == ' ' || s[i - 1] == '\t')) return s.substr(0, i);
  }
  return s;
}

struct Parsed {
  std::map<std::string, Node> top;
  std::string error;
};

Parsed parse_yaml_subset(const std::string& text, const std::string& name) {
  Parsed out;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  std::string current;  // top-level key the indented lines belong to
  Entry* open_sequence = nullptr;
  while (std::getline(in, raw)) {
    ++line_no;
    std::string line = strip_comment(raw);
    if (open_sequence != nullptr) {
      open_sequence->value += " " + trim(line);
      if (line.find(']') != std::string::npos) open_sequence = nullptr;
      continue;
    }
    const std::string t = trim(line);
    if (t.empty() || t[0] == '%' || t == "---" || t == "...") continue;
    const std::size_t indent = line.find_first_not_of(" \t");
    const std::size_t colon = t.find(':');
    if (colon == std::string::npos) {
      out.error = name + ":" + std::to_string(line_no) + ": expected 'key: value', got '" + t + "'";
      return out;
    }
    const std::string key = trim(t.substr(0, colon));
    std::string value = trim(t.substr(colon + 1));
    if (value.rfind("!!opencv-matrix", 0) == 0) value = trim(value.substr(15));
    Entry* entry;
    if (indent == 0) {
      current = key;
      Node& node = out.top[key];
      node.self = {value, line_no};
      entry = &node.self;
    } else {
      if (current.empty()) {
        out.error = name + ":" + std::to_string(line_no) + ": indented key '" + key + "' outside any map";
        return out;
      }
      Entry& child = out.top[current].children[key];
      child = {value, line_no};
      entry = &child;
    }
    if (!value.empty() && value[0] == '[' && value.find(']') == std::string::npos) open_sequence = entry;
  }
  if (open_sequence != nullptr) {
    out.error = name + ":" + std::to_string(open_sequence->line) + ": sequence '[' not closed by ']'";
  }
  return out;
}

bool parse_number(const std::string& s, double* out) {
  const std::string t = trim(s);
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (errno != 0 || end == t.c_str() || trim(std::string(end)) != "" || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_sequence(const std::string& s, std::vector<double>* out, std::string* bad) {
  const std::string t = trim(s);
  if (t.size() < 2 || t.front() != '[' || t.back() != ']') {
    *bad = t;
    return false;
  }
  std::stringstream items(t.substr(1, t.size() - 2));
  std::string item;
  while (std::getline(items, item, ',')) {
    if (trim(item).empty()) continue;
    double v;
    if (!parse_number(item, &v)) {
      *bad = trim(item);
      return false;
    }
    out->push_back(v);
  }
  return true;
}

std::string at(const std::string& name, int line, const std::string& key) {
  return name + ":" + std::to_string(line) + ": " + key + ": ";
}

// A matrix entry in either flavour: rows, cols, data (dt, when present, must be a floating or integer type).
bool read_matrix(const Parsed& p, const std::string& name, const std::string& key, int* rows, int* cols,
                 std::vector<double>* data, std::string* error) {
  const Node& node = p.top.at(key);
  auto child = [&](const char* k) -> const Entry* {
    auto it = node.children.find(k);
    return it == node.children.end() ? nullptr : &it->second;
  };
  const Entry* r = child("rows");
  const Entry* c = child("cols");
  const Entry* d = child("data");
  if (r == nullptr || c == nullptr || d == nullptr) {
    *error = at(name, node.self.line, key) + "expected a matrix with rows, cols and data";
    return false;
  }
  double rv, cv;
  if (!parse_number(r->value, &rv) || rv < 1 || rv != std::floor(rv)) {
    *error = at(name, r->line, key + ".rows") + "expected a positive integer, got '" + r->value + "'";
    return false;
  }
  if (!parse_number(c->value, &cv) || cv < 1 || cv != std::floor(cv)) {
    *error = at(name, c->line, key + ".cols") + "expected a positive integer, got '" + c->value + "'";
    return false;
  }
  if (const Entry* dt = child("dt"); dt != nullptr && dt->value != "d" && dt->value != "f" && dt->value != "i") {
    *error = at(name, dt->line, key + ".dt") + "expected d, f or i, got '" + dt->value + "'";
    return false;
  }
  std::string bad;
  if (!parse_sequence(d->value, data, &bad)) {
    *error = at(name, d->line, key + ".data") + "expected a [ ... ] list of numbers, got '" + bad + "'";
    return false;
  }
  *rows = static_cast<int>(rv);
  *cols = static_cast<int>(cv);
  if (static_cast<int>(data->size()) != *rows * *cols) {
    *error = at(name, d->line, key + ".data") + "expected " + std::to_string(*rows * *cols) +
             " numbers (rows x cols), got " + std::to_string(data->size());
    return false;
  }
  return true;
}

}  // namespace

CalibrationLoad parse_calibration(const std::string& text, const std::string& name) {
  CalibrationLoad out;
  const Parsed p = parse_yaml_subset(text, name);
  if (!p.error.empty()) {
    out.error = p.error;
    return out;
  }
  for (const char* key : {"image_width", "image_height", "camera_matrix"}) {
    if (p.top.find(key) == p.top.end()) {
      out.error = name + ": missing required key '" + key + "'";
      return out;
    }
  }
  for (const char* key : {"image_width", "image_height"}) {
    const Entry& e = p.top.at(key).self;
    double v;
    if (!parse_number(e.value, &v) || v < 1 || v > 65535 || v != std::floor(v)) {
      out.error = at(name, e.line, key) + "expected a positive integer, got '" + e.value + "'";
      return out;
    }
    (std::string(key) == "image_width" ? out.camera.width : out.camera.height) = static_cast<int>(v);
  }
  int rows = 0, cols = 0;
  std::vector<double> K;
  if (!read_matrix(p, name, "camera_matrix", &rows, &cols, &K, &out.error)) return out;
  const int k_line = p.top.at("camera_matrix").self.line;
  if (rows != 3 || cols != 3) {
    out.error =
        at(name, k_line, "camera_matrix") + "expected 3x3, got " + std::to_string(rows) + "x" + std::to_string(cols);
    return out;
  }
  if (!(K[0] > 0.0) || !(K[4] > 0.0)) {
    out.error = at(name, k_line, "camera_matrix") + "expected positive fx (data[0]) and fy (data[4])";
    return out;
  }
  if (std::abs(K[1]) > 1e-9 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    out.error = at(name, k_line, "camera_matrix") + "expected [fx 0 cx; 0 fy cy; 0 0 1] (zero skew)";
    return out;
  }
  out.camera.fx = K[0];
  out.camera.cx = K[2];
  out.camera.fy = K[4];
  out.camera.cy = K[5];
  if (!std::isfinite(K[0]) || !std::isfinite(K[2]) || !std::isfinite(K[4]) || !std::isfinite(K[5])) {
    out.error = at(name, k_line, "camera_matrix") + "expected finite numbers";
    return out;
  }
  // ROS writes the lens model it calibrated: only the pinhole model with radial-tangential distortion is this
  // camera model (an equidistant / fisheye file read as plumb_bob gives wrong poses without a word).
  if (const auto model = p.top.find("distortion_model"); model != p.top.end()) {
    std::string value = model->second.self.value;
    if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') && value.back() == value.front()) {
      value = value.substr(1, value.size() - 2);
    }
    if (value != "plumb_bob" && value != "radial-tangential" && value != "radtan") {
      out.error = at(name, model->second.self.line, "distortion_model") + "'" + value +
                  "' is not supported: the camera model is pinhole with k1 k2 p1 p2 [k3] (plumb_bob)" +
                  (value == "equidistant" || value == "fisheye" || value == "kannala_brandt"
                       ? "; a fisheye lens needs recalibrating with that model (arkin calibrate)"
                       : "");
      return out;
    }
  }
  out.camera.distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  if (p.top.find("distortion_coefficients") != p.top.end()) {
    std::vector<double> D;
    if (!read_matrix(p, name, "distortion_coefficients", &rows, &cols, &D, &out.error)) return out;
    if ((rows != 1 && cols != 1) || (D.size() != 4 && D.size() != 5)) {
      out.error = at(name, p.top.at("distortion_coefficients").self.line, "distortion_coefficients") +
                  "expected 4 or 5 coefficients (k1 k2 p1 p2 [k3]) in one row or column, got " + std::to_string(rows) +
                  "x" + std::to_string(cols);
      return out;
    }
    // Bounds far beyond any real lens (wide angle: |k1| < 1, |k3| up to a few; decentring |p| < 0.1): a
    // coefficient past them is a broken file, and would send every undistorted point to infinity.
    static constexpr double kBound[5] = {100.0, 100.0, 1.0, 1.0, 100.0};
    static constexpr const char* kName[5] = {"k1", "k2", "p1", "p2", "k3"};
    for (std::size_t i = 0; i < D.size(); ++i) {
      if (!std::isfinite(D[i]) || std::abs(D[i]) > kBound[i]) {
        char bound[32];
        std::snprintf(bound, sizeof bound, "%g", kBound[i]);
        out.error = at(name, p.top.at("distortion_coefficients").self.line, "distortion_coefficients") + kName[i] +
                    " = " + std::to_string(D[i]) + " is outside +-" + bound;
        return out;
      }
      out.camera.distortion[i] = D[i];
    }
  }
  out.ok = true;
  return out;
}

CalibrationLoad load_calibration_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    CalibrationLoad out;
    out.error = path + ": is a folder, expected a calibration file";
    return out;
  }
  std::ifstream file(path);
  if (!file) {
    CalibrationLoad out;
    out.error = path + ": cannot open calibration file";
    return out;
  }
  std::stringstream text;
  text << file.rdbuf();
  return parse_calibration(text.str(), path);
}

}  // namespace arkin::vision
