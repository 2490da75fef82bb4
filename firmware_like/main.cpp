// arkin: the augmented-reality multibody animation loop and its tools. Subcommands register themselves
// (firmware_like/commands/); this file only builds the command line and dispatches.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "firmware_like/command_registry.hpp"
#include "firmware_like/version.hpp"

namespace arkin_main {  // named: `arkin` is a unity build (CMakeLists.txt)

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

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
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
