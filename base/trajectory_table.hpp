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
  [[nodiscard]] std::size_t rows() const { return lines.size(); }
  [[nodiscard]] double at(std::size_t row, std::size_t column) const { return cells[row * columns.size() + column]; }
  double& at(std::size_t row, std::size_t column) { return cells[row * columns.size() + column]; }
  // Index of the column named `column`, or -1.
  [[nodiscard]] int find(std::string_view column) const;
};

// "" on success, else "file:line: problem". Blank lines and lines starting with '#' are skipped; CRLF accepted.
std::string parse_trajectory_table(std::string_view text, const std::string& name, TrajectoryTable& out);
std::string load_trajectory_table(const std::string& path, TrajectoryTable& out);

// Checks column `column` of every row against [lower, upper]. Outside: an error "file:line: column N (name): value
// outside [lower, upper]", or with `clamp` the value clamped and `clamped` counted. "" when fine.
std::string check_positions(TrajectoryTable& table, std::size_t column, double lower, double upper, bool clamp,
                            std::size_t& clamped);

}  // namespace arkin
