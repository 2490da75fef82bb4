#include "firmware_like/data_paths.hpp"

#include <filesystem>
#include <system_error>

namespace arkin::data {

namespace fs = std::filesystem;

std::string program_folder() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::string find(const std::string& relative) {
  std::error_code ec;
  if (fs::exists(relative, ec)) return relative;
  const std::string folder = program_folder();
#if defined(ARKIN_SOURCE_DIR) && defined(ARKIN_BUILD_BIN_DIR)
  // The program where the build put it reads the tree it was built from (never an installed or unpacked copy: a
  // package must not depend on the build machine's checkout).
  std::error_code same_ec;
  if (!folder.empty() && fs::equivalent(folder, ARKIN_BUILD_BIN_DIR, same_ec)) {
    const fs::path in_source = fs::path(ARKIN_SOURCE_DIR) / relative;
    if (fs::exists(in_source, ec)) return in_source.string();
  }
#endif
  const fs::path installed = fs::path(folder.empty() ? "/usr/bin" : folder) / ".." / "share" / "arkin" / relative;
  return installed.lexically_normal().string();
}

}  // namespace arkin::data
