// `arkin version`: the version and what this build contains, for bug reports.
#include "firmware_like/version.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "firmware_like/command_registry.hpp"

namespace arkin_version_command {  // named: `arkin` is a unity build (CMakeLists.txt)

arkin::cli::Action setup(CLI::App& /*app*/) {
  return [] {
    std::printf("arkin %s\n", arkin::kVersion);
#if defined(__aarch64__)
    std::printf("target: aarch64\n");
#elif defined(__arm__)
    std::printf("target: armhf\n");
#else
    std::printf("target: x86_64\n");
#endif
    std::printf("compiler: %s\n", __VERSION__);
    std::printf("build: %s%s%s\n", arkin::kBuildVariant, arkin::kAbsentCommands[0] != '\0' ? " (without: " : "",
                arkin::kAbsentCommands[0] != '\0' ? (std::string(arkin::kAbsentCommands) + ")").c_str() : "");
    return 0;
  };
}

const bool registered = arkin::cli::register_command({"version", "print the version and build details", setup});

}  // namespace arkin_version_command
