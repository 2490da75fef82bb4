// The arkin program's subcommands. Each file in firmware_like/commands/ registers one at start-up:
//
//   namespace {
//   arkin::cli::Action setup(CLI::App& app) {          // add options and flags to `app`
//     auto options = std::make_shared<Options>();
//     app.add_option("--model", options->model, "robot model file")->required();
//     return [options] { return run(*options); };       // runs after parsing; returns the exit code
//   }
//   const bool registered = arkin::cli::register_command({"fk", "print the tool pose for joint values", setup});
//   }  // namespace
//
// A command with its own subcommands (arkin model info) adds them to `app` in setup and returns the
// action that dispatches among them.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace arkin::cli {

using Action = std::function<int()>;

struct Command {
  std::string name;
  std::string summary;
  std::function<Action(CLI::App&)> setup;
};

// Start-up only (static initialisation). Returns true so it can initialise a namespace-scope constant.
bool register_command(Command command);
const std::vector<Command>& registered_commands();

}  // namespace arkin::cli
