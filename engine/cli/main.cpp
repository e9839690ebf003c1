// The `speedy` command line: subcommands are registered by the other files of this folder.

#include <algorithm>
#include <cstdio>
#include <exception>
#include <map>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <opencv2/core/utility.hpp>

#include "command_registry.hpp"

namespace speedy::cli {

std::vector<RegisteredCommand>& registeredCommands() {
  static std::vector<RegisteredCommand> commands;
  return commands;
}

CommandRegistration::CommandRegistration(std::string parent_name, AddCommandFn add) {
  registeredCommands().push_back({std::move(parent_name), std::move(add)});
}

}  // namespace speedy::cli

int main(int argc, char** argv) {
  // Logs (the servers' sessions, warnings) go to stderr, leaving stdout to each command's output.
  spdlog::set_default_logger(spdlog::stderr_color_mt("speedy"));
  // speedy runs in parallel by processes (`--jobs`, one trial per core); OpenCV's own thread pool
  // in each of them would oversubscribe the cores and spin. Its results do not depend on it.
  cv::setNumThreads(1);
  CLI::App app{"speedy: a simulation testbed for the Pioneer 1 that docks itself to recharge"};
  app.require_subcommand(1);
  int exit_code = 0;

  // Group commands ("bench") are made once, then each registration adds to its parent.
  std::map<std::string, CLI::App*> parents{{"", &app}};
  auto& commands = speedy::cli::registeredCommands();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const auto& a, const auto& b) { return a.parent_name < b.parent_name; });
  for (const auto& command : commands) {
    auto parent = parents.find(command.parent_name);
    if (parent == parents.end()) {
      CLI::App* group = app.add_subcommand(command.parent_name, "");
      group->require_subcommand(1);
      parent = parents.emplace(command.parent_name, group).first;
    }
    command.add(*parent->second, exit_code);
  }
  if (auto bench = parents.find("bench"); bench != parents.end()) {
    bench->second->description("Measure speed: physics, render, vision, trial");
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  } catch (const std::exception& error) {
    std::string command_path = "speedy";
    for (const CLI::App* sub = &app; !sub->get_subcommands().empty();) {
      sub = sub->get_subcommands().front();
      command_path += " " + sub->get_name();
    }
    std::fprintf(stderr, "%s: error: %s\n", command_path.c_str(), error.what());
    return 1;
  }
  return exit_code;
}
