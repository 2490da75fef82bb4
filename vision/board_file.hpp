// Board files (TOML) -> Board (start-up only; allocates, never used in the frame loop).
//
//   family = "tag36h11"          # any family of families.hpp
//   side_m = 0.04                # default black-square side for markers that give none (optional)
//   [[markers]]
//   id = 0
//   side_m = 0.04                # optional when the default is set
//   pose = { translation = [0.0, 0.0, 0.0], rpy_deg = [0.0, 0.0, 0.0] }   # T_board_marker (base/config/pose_table.hpp)
//
// Errors name file:line: key: problem, one line each, all of them at once, e.g.
//   board.toml:9: markers[1].id: marker id 3 is on the board twice
#pragma once

#include <optional>
#include <string>

#include "vision/board.hpp"

namespace arkin::vision {

struct BoardLoad {
  std::optional<Board> board;
  std::string errors;  // one line per problem when !board
};

BoardLoad load_board_file(const std::string& path);
// Same, from text in memory; `display_name` is what messages call the file.
BoardLoad load_board_from_string(const std::string& text, const std::string& display_name);

}  // namespace arkin::vision
