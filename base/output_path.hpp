// Output files (videos, PNGs, telemetry) may name folders that do not exist yet: create them.
// Start-up / exit work only (std::filesystem allocates).
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

namespace arkin {

// Creates the folders leading to `path`; failures surface when the file itself is opened.
inline void create_parent_folders(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ignored;
    std::filesystem::create_directories(parent, ignored);
  }
}

}  // namespace arkin
