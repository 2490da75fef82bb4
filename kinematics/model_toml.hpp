// The native robot model format (TOML), documented in docs/KINEMATICS.md. Start-up only: allocates,
// and every problem is reported as "file:line: key: problem" (all of them, not only the first).
#pragma once

#include <string>
#include <string_view>

#include "kinematics/robot_model.hpp"

namespace arkin::kinematics {

// Reads and builds the model. Visual file names are resolved against the model file's folder.
BuiltModel load_model(const std::string& path);
// Same from text; `display_name` names the file in messages, `folder` resolves visual files.
BuiltModel load_model_string(std::string_view text, const std::string& display_name, const std::string& folder);

}  // namespace arkin::kinematics
