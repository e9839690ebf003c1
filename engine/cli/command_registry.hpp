#pragma once
// Each engine/cli/*.cpp file adds its own subcommands to `speedy` by defining a static
// CommandRegistration; main() collects them. This keeps each command next to its own code.
//
//   const speedy::cli::CommandRegistration kRegistration{"", [](CLI::App& parent, int& exit_code) {
//     auto* command = parent.add_subcommand("map-check", "Load a map and print what it holds");
//     ...
//     command->callback([&exit_code] { exit_code = ...; });
//   }};
//
// `parent_name` "" registers a top-level subcommand; "bench" registers under `speedy bench`.
// Callbacks report failure by setting exit_code (non-zero) or by throwing; main() turns an exception
// into a one-line error naming the subcommand.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace speedy::cli {

using AddCommandFn = std::function<void(CLI::App& parent, int& exit_code)>;

struct CommandRegistration {
  CommandRegistration(std::string parent_name, AddCommandFn add);
};

struct RegisteredCommand {
  std::string parent_name;
  AddCommandFn add;
};

std::vector<RegisteredCommand>& registeredCommands();

}  // namespace speedy::cli
