#include "hal/stream/target_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace arkin::hal {

namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t at = 0;
  while (true) {
    const std::size_t comma = line.find(',', at);
    std::string_view cell = line.substr(at, comma == std::string_view::npos ? std::string_view::npos : comma - at);
    while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r')) cell.remove_suffix(1);
    cells.push_back(cell);
    if (comma == std::string_view::npos) break;
    at = comma + 1;
  }
  return cells;
}

}  // namespace

std::string parse_target_csv(std::string_view text, const std::string& name, std::size_t joints,
                             TargetTrajectory& out) {
  out = TargetTrajectory{};
  out.joints = joints;
  if (joints == 0 || joints > limits::kMaxNodes)
    return name + ": joints must be 1.." + std::to_string(limits::kMaxNodes);
  std::size_t at = 0;
  int line_no = 0;
  bool header = false;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(at, end - at);
    at = end + 1;
    ++line_no;
    if (line.empty() || line == "\r" || line.front() == '#') continue;
    const std::vector<std::string_view> cells = split(line);
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (!header) {
      if (cells.empty() || cells[0] != "t") return where + "expected a header row starting with t,q1,...";
      for (std::size_t j = 0; j < joints; ++j) {
        const std::string want = "q" + std::to_string(j + 1);
        if (cells.size() <= j + 1 || cells[j + 1] != want) {
          return where + "expected column " + std::to_string(j + 2) + " to be " + want + " (header t,q1..q" +
                 std::to_string(joints) + ")";
        }
      }
      header = true;
      continue;
    }
    if (cells.size() < joints + 1) {
      return where + "expected " + std::to_string(joints + 1) + " values, got " + std::to_string(cells.size());
    }
    double values[limits::kMaxNodes + 1];
    for (std::size_t c = 0; c <= joints; ++c) {
      const std::string cell(cells[c]);
      char* stop = nullptr;
      errno = 0;
      values[c] = std::strtod(cell.c_str(), &stop);
      if (cell.empty() || *stop != '\0' || errno != 0 || !std::isfinite(values[c])) {
        return where + "column " + std::to_string(c + 1) + ": expected a finite number, got \"" + cell + "\"";
      }
    }
    if (!out.t_s.empty() && !(values[0] > out.t_s.back())) return where + "t must increase from row to row";
    out.t_s.push_back(values[0]);
    JointArray q{};
    for (std::size_t j = 0; j < joints; ++j) q[j] = values[j + 1];
    out.q.push_back(q);
  }
  if (!header) return name + ": empty file (expected a header row t,q1,...)";
  if (out.t_s.empty()) return name + ": no data rows after the header";
  return {};
}

std::string load_target_csv(const std::string& path, std::size_t joints, TargetTrajectory& out) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open: " + std::strerror(errno);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_target_csv(buffer.str(), path, joints, out);
}

void sample_trajectory(const TargetTrajectory& tr, TrajectoryCursor& cursor, double t_s, JointArray& out) noexcept {
  const std::size_t n = tr.t_s.size();
  if (n == 0) return;
  if (cursor.row >= n || tr.t_s[cursor.row] > t_s) cursor.row = 0;
  while (cursor.row + 1 < n && tr.t_s[cursor.row + 1] <= t_s) ++cursor.row;
  const std::size_t i = cursor.row;
  if (i + 1 >= n || t_s <= tr.t_s[0]) {
    const std::size_t k = t_s <= tr.t_s[0] ? 0 : n - 1;
    for (std::size_t j = 0; j < tr.joints; ++j) out[j] = tr.q[k][j];
    return;
  }
  const double w = (t_s - tr.t_s[i]) / (tr.t_s[i + 1] - tr.t_s[i]);
  for (std::size_t j = 0; j < tr.joints; ++j) out[j] = tr.q[i][j] + w * (tr.q[i + 1][j] - tr.q[i][j]);
}

}  // namespace arkin::hal
