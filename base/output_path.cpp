#include "base/output_path.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace arkin {

namespace {

namespace fs = std::filesystem;

// The folder `folder` exists afterwards, or the reason it does not.
std::string ensure_folder(const fs::path& folder, const std::string& what) {
  std::error_code ec;
  if (fs::is_directory(folder, ec)) return "";
  if (fs::exists(folder, ec)) return folder.string() + " is not a folder (" + what + ")";
  const fs::path parent = folder.parent_path().empty() ? fs::path(".") : folder.parent_path();
  if (!fs::is_directory(parent, ec)) {
    return "folder " + parent.string() + " does not exist (" + what +
           "; only the last folder of an output path is created)";
  }
  if (!fs::create_directory(folder, ec)) {
    return "cannot create folder " + folder.string() + " (" + what + "): " + ec.message();
  }
  std::fprintf(stderr, "arkin: created folder %s\n", folder.string().c_str());
  return "";
}

// Opens `path` for writing without truncating it; removes it again when the probe created it.
std::string probe_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  const bool existed = fs::exists(path, ec);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return "cannot write " + path + " (" + what + "): " + std::strerror(errno);
  ::close(fd);
  if (!existed) ::unlink(path.c_str());
  return "";
}

}  // namespace

std::string prepare_output_file(const std::string& path, const std::string& what) {
  if (path.empty()) return "empty output path (" + what + ")";
  std::error_code ec;
  if (fs::is_directory(path, ec)) return path + " is a folder, expected a file name (" + what + ")";
  const fs::path folder = fs::path(path).parent_path();
  if (!folder.empty()) {
    std::string error = ensure_folder(folder, what);
    if (!error.empty()) return error;
  }
  return probe_file(path, what);
}

std::string prepare_output_folder(const std::string& folder, const std::string& what) {
  const fs::path f = folder.empty() ? fs::path(".") : fs::path(folder);
  std::string error = ensure_folder(f, what);
  if (!error.empty()) return error;
  return probe_file((f / ".arkin-write-probe").string(), what);
}

}  // namespace arkin
