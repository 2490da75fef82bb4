#include "base/trajectory_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "base/printable.hpp"

namespace arkin {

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

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

}  // namespace

int TrajectoryTable::find(std::string_view column) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == column) return static_cast<int>(i);
  }
  return -1;
}

std::string parse_trajectory_table(std::string_view text, const std::string& name, TrajectoryTable& out,
                                   std::string_view time) {
  out = TrajectoryTable{};
  out.name = name;
  std::size_t at = 0;
  int line_no = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(at, end - at);
    at = end + 1;
    ++line_no;
    if (line.empty() || line == "\r" || line.front() == '#') continue;
    const std::vector<std::string_view> cells = split(line);
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (out.columns.empty()) {
      if (time == "t" && cells[0] != "t")
        return where + "expected a header row starting with t (t,q1,...), got '" + printable(cells[0]) + "'";
      for (const std::string_view c : cells) {
        if (c.empty()) return where + "an empty column name in the header";
        out.columns.emplace_back(c);
      }
      const int t = out.find(time);
      if (t < 0) return where + "no column named '" + printable(time) + "' (the time column)";
      out.time_column = static_cast<std::size_t>(t);
      continue;
    }
    if (cells.size() != out.columns.size()) {
      return where + "expected " + std::to_string(out.columns.size()) + " values (as the header), got " +
             std::to_string(cells.size());
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string cell(cells[c]);
      char* stop = nullptr;
      errno = 0;
      const double v = std::strtod(cell.c_str(), &stop);
      if (cell.empty() || *stop != '\0' || errno == ERANGE || !std::isfinite(v)) {
        return where + "column " + std::to_string(c + 1) + " (" + out.columns[c] +
               "): expected a finite number, got '" + printable(cell) + "'";
      }
      out.cells.push_back(v);
    }
    out.lines.push_back(line_no);
    const std::size_t row = out.rows() - 1;
    const std::size_t t = out.time_column;
    if (row > 0 && !(out.at(row, t) > out.at(row - 1, t))) {
      return where + "column " + std::to_string(t + 1) + " (" + out.columns[t] + "): " + number_text(out.at(row, t)) +
             " after " + number_text(out.at(row - 1, t)) + "; time must increase from row to row";
    }
  }
  if (out.columns.empty()) return name + ": empty file (expected a header row t,q1,...)";
  if (out.rows() == 0) return name + ": no data rows after the header";
  return {};
}

std::string load_trajectory_table(const std::string& path, TrajectoryTable& out, std::string_view time) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return path + ": is a folder, expected a trajectory CSV";
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open: " + std::strerror(errno);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_trajectory_table(buffer.str(), path, out, time);
}

std::string check_positions(TrajectoryTable& table, std::size_t column, double lower, double upper, bool clamp,
                            std::size_t& clamped) {
  for (std::size_t r = 0; r < table.rows(); ++r) {
    double& v = table.at(r, column);
    if (v >= lower && v <= upper) continue;
    if (!clamp) {
      return table.name + ":" + std::to_string(table.lines[r]) + ": column " + std::to_string(column + 1) + " (" +
             table.columns[column] + "): " + number_text(v) + " is outside the joint's limits [" + number_text(lower) +
             ", " + number_text(upper) + "] (--clamp to clamp)";
    }
    v = v < lower ? lower : upper;
    ++clamped;
  }
  return {};
}

}  // namespace arkin
