#include "firmware_like/command_registry.hpp"

#include <algorithm>

namespace arkin::cli {
namespace {
// Function-local static: safe to use from other translation units' static initialisers.
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace

bool register_command(Command command) {
  auto& commands = registry();
  commands.push_back(std::move(command));
  std::sort(commands.begin(), commands.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  return true;
}

const std::vector<Command>& registered_commands() {
  return registry();
}

}  // namespace arkin::cli
