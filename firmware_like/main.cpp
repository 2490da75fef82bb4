// arkin: the augmented-reality multibody animation loop and its tools. Subcommands register themselves
// (firmware_like/commands/); this file only builds the command line and dispatches.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "firmware_like/command_registry.hpp"
#include "firmware_like/version.hpp"

namespace arkin_main {  // named: `arkin` is a unity build (CMakeLists.txt)

// Exit codes, the same in every command (README): 0 ok, 1 input error, 2 usage, 3 safe stop / unsolved.
constexpr int kUsageError = 2;

// A subcommand of the full program that this build leaves out (the firmware build: those that need OpenCV).
bool is_absent(const std::string& name) {
  const std::string absent = std::string(" ") + arkin::kAbsentCommands + " ";
  return !name.empty() && absent.find(" " + name + " ") != std::string::npos;
}

int run(int argc, char** argv) {
  CLI::App app{"arkin: augmented-reality multibody animation for a robot arm"};
  app.set_version_flag("--version", std::string("arkin ") + arkin::kVersion);
  app.require_subcommand(1);
  app.fallthrough(false);

  std::vector<std::pair<CLI::App*, arkin::cli::Action>> actions;
  for (const arkin::cli::Command& command : arkin::cli::registered_commands()) {
    CLI::App* sub = app.add_subcommand(command.name, command.summary);
    actions.emplace_back(sub, command.setup(*sub));
  }

  // An unknown first word is a mistyped command, not a missing one.
  bool known = argc < 2 || argv[1][0] == '-';
  std::string names;
  for (const arkin::cli::Command& command : arkin::cli::registered_commands()) {
    names += (names.empty() ? "" : ", ") + command.name;
    known = known || command.name == argv[1];
  }
  if (!known && is_absent(argv[1])) {
    std::fprintf(stderr, "arkin: '%s' is not in this build (%s build; commands: %s; docs/DEPLOY.md)\n", argv[1],
                 arkin::kBuildVariant, names.c_str());
    return kUsageError;
  }
  if (!known) {
    std::fprintf(stderr, "arkin: unknown command '%s' (commands: %s; arkin --help)\n", argv[1], names.c_str());
    return kUsageError;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other command-line mistake is a usage error, the same in every command.
    const int code = app.exit(e);
    return code == 0 ? 0 : kUsageError;
  }
  for (auto& [sub, action] : actions) {
    if (sub->parsed()) {
      try {
        return action();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "arkin %s: %s\n", sub->get_name().c_str(), e.what());
        return 1;
      }
    }
  }
  return 2;
}

}  // namespace arkin_main

int main(int argc, char** argv) {
  try {
    return arkin_main::run(argc, argv);
  } catch (const std::exception& e) {  // start-up failures: one clear line, never an abort
    std::fprintf(stderr, "arkin: %s\n", e.what());
    return 1;
  }
}
