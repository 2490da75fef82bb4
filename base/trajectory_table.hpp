// The one reader of trajectory CSV files (replay in `arkin run`, `arkin can-stream`): a header row of column names
// whose first is `t`, then rows of finite numbers with `t` strictly increasing. Every problem names the file, the
// line and the column. Joint positions are checked against limits by check_positions(): outside them is an error,
// or, when asked (`--clamp`), clamped and counted. Start-up only (allocates).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace arkin {

struct TrajectoryTable {
  std::string name;                  // the file, for messages
  std::vector<std::string> columns;  // header, columns[0] == "t"
  std::vector<double> cells;         // row-major, rows() x columns.size()
  std::vector<int> lines;            // the file's line of each row
  std::size_t time_column = 0;       // the column that must increase
  [[nodiscard]] std::size_t rows() const { return lines.size(); }
  [[nodiscard]] double at(std::size_t row, std::size_t column) const { return cells[row * columns.size() + column]; }
  double& at(std::size_t row, std::size_t column) { return cells[row * columns.size() + column]; }
  // Index of the column named `column`, or -1.
  [[nodiscard]] int find(std::string_view column) const;
};

// "" on success, else "file:line: problem". Blank lines and lines starting with '#' are skipped; CRLF accepted.
// `time` names the time column: "t" must come first (arkin's own files); another name (another solver's file,
// through a mapping) may be anywhere in the header.
std::string parse_trajectory_table(std::string_view text, const std::string& name, TrajectoryTable& out,
                                   std::string_view time = "t");
std::string load_trajectory_table(const std::string& path, TrajectoryTable& out, std::string_view time = "t");

// Checks column `column` of every row against [lower, upper]. Outside: an error "file:line: column N (name): value
// outside [lower, upper]", or with `clamp` the value clamped and `clamped` counted. "" when fine.
std::string check_positions(TrajectoryTable& table, std::size_t column, double lower, double upper, bool clamp,
                            std::size_t& clamped);

}  // namespace arkin
