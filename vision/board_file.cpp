#include "vision/board_file.hpp"

#include <algorithm>
#include <cstdio>
#include <set>

#include "base/config/pose_table.hpp"
#include "base/config/reader.hpp"

namespace arkin::vision {
namespace {

BoardLoad read_board(const config::Loaded& loaded) {
  if (!loaded.reader) return {std::nullopt, loaded.error};
  const config::Reader& root = *loaded.reader;
  root.reject_unknown_keys({"family", "side_m", "markers"});
  Board board;
  const std::string family = root.string("family");
  board.family = find_family(family);
  if (board.family == nullptr && root.has("family")) {
    std::string known;
    for (int i = 0; i < kGeneratedFamilyCount; ++i) known += std::string(i ? ", " : "") + kGeneratedFamilies[i].name;
    root.error("family", "unknown family \"" + family + "\" (known: " + known + ")");
  }
  const bool has_default_side = root.has("side_m");
  const double default_side = has_default_side ? root.number_in("side_m", 0.002, 2.0) : 0.0;
  const std::vector<config::Reader> markers = root.tables("markers");
  if (markers.empty()) root.error("markers", "expected at least one [[markers]] entry");
  if (markers.size() > limits::kMaxBoardMarkers) {
    root.error("markers", "a board holds at most " + std::to_string(limits::kMaxBoardMarkers) + " markers, got " +
                              std::to_string(markers.size()));
  }
  std::set<int> ids;
  for (const config::Reader& m : markers) {
    m.reject_unknown_keys({"id", "side_m", "pose"});
    const int max_id = board.family != nullptr ? board.family->code_count - 1 : 4095;
    const int id = static_cast<int>(m.integer_in("id", 0, max_id));
    double side = default_side;
    if (m.has("side_m") || !has_default_side) side = m.number_in("side_m", 0.002, 2.0);
    const Pose3 T_board_marker = m.has("pose") ? config::read_pose_table(m.table("pose")) : Pose3::identity();
    if (m.has("id") && !ids.insert(id).second) {
      m.error("id", "marker id " + std::to_string(id) + " is on the board twice");
    }
    if (!root.ok()) continue;  // keep reading to report every problem; build only while the file is clean
    if (const Status s = add_board_marker(board, id, side, T_board_marker); !s.is_ok()) {
      m.error("id", s.message());
    }
  }
  // Two markers cannot be printed at one spot (a copied entry whose pose was not edited): centres closer than half
  // the smaller side. Faces of a cube, the closest real neighbours, are 0.71 sides apart.
  for (std::size_t i = 0; root.ok() && i < board.markers.size(); ++i) {
    for (std::size_t j = i + 1; j < board.markers.size(); ++j) {
      const BoardMarker& a = board.markers[i];
      const BoardMarker& b = board.markers[j];
      const double distance = (a.T_board_marker.t - b.T_board_marker.t).norm();
      if (distance < 0.5 * std::min(a.side_m, b.side_m)) {
        char text[160];
        std::snprintf(text, sizeof text, "markers %d and %d are at one spot (centres %.4f m apart, sides %g and %g m)",
                      a.id, b.id, distance, a.side_m, b.side_m);
        markers[j].error("pose", text);
      }
    }
  }
  if (!root.ok()) return {std::nullopt, root.errors().text()};
  return {board, ""};
}

}  // namespace

BoardLoad load_board_file(const std::string& path) {
  return read_board(config::load_file(path));
}

BoardLoad load_board_from_string(const std::string& text, const std::string& display_name) {
  return read_board(config::load_string(text, display_name));
}

}  // namespace arkin::vision
