// Writing results back into a scene file (start-up / tool code, allocates): the [pen] table that
// `arkin pen calibrate` finds and the named [[frames]] entries that `arkin pen pick-frame` picks.
//
// The edit is textual so the user's comments and layout survive: the existing [pen] table, or the [[frames]] entry
// with the same name, is replaced in place (its header line up to the next table header, comments that lead into
// the next table stay with it); otherwise the new table is appended at the end. Header positions come from toml++'s
// source regions, not from guessing at lines. The edited text is loaded with load_scene_from_string before anything
// is written, and the file is replaced atomically (written next to it, then renamed), so a failed edit never leaves
// a broken scene.
#pragma once

#include <string>

#include "firmware_like/scene/scene.hpp"

namespace arkin::scene {

struct SceneEdit {
  std::string text;   // the edited scene
  std::string error;  // non-empty: the edit was refused (the reason)
};

SceneEdit set_pen_table(const std::string& text, const std::string& display_name, const Pen& pen);
SceneEdit set_frame(const std::string& text, const std::string& display_name, const CommunicationFrame& frame);

// Read `path`, apply the edit, validate, replace the file. Empty string on success, else why not.
std::string write_pen_table(const std::string& path, const Pen& pen);
std::string write_frame(const std::string& path, const CommunicationFrame& frame);

}  // namespace arkin::scene
