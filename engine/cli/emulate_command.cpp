// `speedy emulate`: the simulated lab served over the Pioneer protocol, as MobileSim serves its
// robots: TCP (port 8101 by default), optionally a pseudo-terminal that behaves like the robot's
// serial port, and optionally the rendered camera through the vision server, so the original
// two-program architecture (or `speedy dock --robot tcp:... --vision tcp:...`) runs against it.

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "speedy/engine/config.hpp"
#include "speedy/engine/emulator_session.hpp"
#include "speedy/hw/pioneer_server.hpp"
#include "speedy/hw/pseudo_terminal.hpp"
#include "speedy/hw/shutdown_signal.hpp"
#include "speedy/render/lighting.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::cli {
namespace {

struct EmulateOptions {
  std::string map_path;
  int port = 8101;
  bool no_tcp = false;
  std::string bind_address = "127.0.0.1";
  std::string pty_link;
  int vision_port = 0;
  double speed = 1.0;
  std::string start;
  std::uint64_t seed = 1;
  std::string lighting = "nominal";
  RealismOptions realism;
  double duration_s = 0.0;
  int max_clients = hw::PioneerServerConfig{}.max_sessions;
  bool quiet = false;
  std::string config_path;
  std::string detector = "improved";
};

int runEmulate(const EmulateOptions& options) {
  if (!(options.speed >= 0.0)) throw std::invalid_argument("--speed must be >= 0 (0: unpaced)");
  if (options.no_tcp && options.pty_link.empty()) {
    throw std::invalid_argument("--no-tcp needs --pty: the robot must be reachable somehow");
  }
  const std::string map_path =
      options.map_path.empty() ? defaultMapPath().string() : options.map_path;
  const engine::Config effective = engine::loadConfigOrDefaults(options.config_path);
  const world::LabMap map = world::loadMap(map_path);
  const robot::Pose2D start = startPoseOrHome(options.start, map, map_path);
  const render::Lighting lighting =
      render::parseLighting(options.lighting, options.seed, effective.lighting);

  const engine::TrialRealism realism =
      engine::drawTrialRealism(realismPlan(options.realism), effective.realism, options.seed);
  engine::EmulatorSessionConfig config;
  config.start = start;
  config.seed = options.seed;
  config.lighting = lighting;
  config.realism = realism;
  config.config = effective;
  config.detector = controller::vision::parseDetectorKind(options.detector);
  config.speed = options.speed;
  config.bind_address = options.bind_address;
  if (!options.no_tcp) config.robot_port = options.port;
  if (options.vision_port > 0) config.vision_port = options.vision_port;
  config.max_clients = options.max_clients;
  if (!options.quiet) {
    config.robot_log = [](const std::string& line) { spdlog::info("emulate: {}", line); };
    config.vision_log = [](const std::string& line) { spdlog::info("emulate: vision: {}", line); };
  }
  engine::EmulatorSession session(map, config);
  if (!options.pty_link.empty()) {
    auto pty = hw::PseudoTerminal::open(options.pty_link);
    const std::string description = "pty " + pty->slavePath() + " (link " + pty->linkPath() + ")";
    session.addLine(std::move(pty), description);
  }
  hw::PioneerServer& server = session.server();
  const engine::EmulatedPioneer& robot = session.robot();

  std::string where;
  for (const std::string& item : session.serving()) where += (where.empty() ? "" : ", ") + item;
  std::printf(
      "speedy emulate: robot Speedy at (%.0f mm, %.0f mm, %.0f deg) in %s; serving %s; "
      "speed %gx; configuration %s; realism %s; Ctrl-C to stop\n",
      start.x_mm, start.y_mm, start.heading_deg, map_path.c_str(), where.c_str(), options.speed,
      engine::configHash(effective).c_str(), options.realism.mode.c_str());
  std::fflush(stdout);

  hw::installShutdownHandlers();
  const auto began = hw::Clock::now();
  while (!hw::shutdownRequested() && !server.exitRequested()) {
    server.runCycle();
    if (options.duration_s > 0.0 &&
        std::chrono::duration<double>(hw::Clock::now() - began).count() >= options.duration_s) {
      break;
    }
  }
  session.stop();

  const hw::ServerStats stats = server.stats();
  const robot::Pose2D final_pose = robot.truePose();
  std::printf(
      "speedy emulate: %s after %.1f s simulated: %llu status packets sent, %llu commands, "
      "%llu rejected packets, %llu clients refused, %llu sessions closed on failure, %llu on "
      "stalling; robot at (%.0f mm, %.0f mm, %.1f deg)\n",
      server.exitRequested()    ? fmt::format("SIM_EXIT {}", server.exitCode()).c_str()
      : hw::shutdownRequested() ? "interrupted"
                                : "done",
      robot.timeS(), static_cast<unsigned long long>(stats.statuses_sent),
      static_cast<unsigned long long>(stats.commands_received),
      static_cast<unsigned long long>(stats.rejected_packets),
      static_cast<unsigned long long>(stats.sessions_refused),
      static_cast<unsigned long long>(stats.sessions_failed),
      static_cast<unsigned long long>(stats.sessions_stalled), final_pose.x_mm, final_pose.y_mm,
      final_pose.heading_deg);
  return server.exitRequested() ? server.exitCode() : 0;
}

const CommandRegistration kRegistration{
    "", [](CLI::App& parent, int& exit_code) {
      auto options = std::make_shared<EmulateOptions>();
      auto* command = parent.add_subcommand(
          "emulate",
          "Serve the simulated Speedy over the Pioneer protocol (TCP like MobileSim, a "
          "pseudo-terminal like its serial port, the camera through the vision server)");
      command->add_option("--map", options->map_path, "ARIA .map file (default: maps/lab.map)");
      command
          ->add_option("--port", options->port, "TCP port for robot clients (MobileSim's is 8101)")
          ->capture_default_str()
          ->check(CLI::Range(0, 65535));
      command->add_flag("--no-tcp", options->no_tcp, "Serve no TCP port (needs --pty)");
      command->add_option("--bind", options->bind_address, "Address to listen on")
          ->capture_default_str();
      command->add_option(
          "--pty", options->pty_link,
          "Also serve a pseudo-terminal, with a symlink at this path (e.g. /tmp/speedy-pty)");
      command
          ->add_option(
              "--vision-port", options->vision_port,
              "Serve the rendered camera through the vision server on this port (e.g. 20000)")
          ->check(CLI::Range(1, 65535));
      command
          ->add_option("--speed", options->speed, "Simulated seconds per real second (0: unpaced)")
          ->capture_default_str();
      command->add_option("--start", options->start,
                          "Start pose X_MM,Y_MM,TH_DEG (default: the map's RobotHome)");
      command->add_option("--seed", options->seed, "Seed of every random stream")
          ->capture_default_str();
      command
          ->add_option("--lighting", options->lighting,
                       "Lighting of the rendered camera (see render)")
          ->capture_default_str();
      addRealismOptions(command, options->realism);
      command->add_option("--duration", options->duration_s,
                          "Stop after this many real seconds (0: never)");
      command
          ->add_option("--max-clients", options->max_clients,
                       "TCP robot clients served at once; more are refused")
          ->capture_default_str()
          ->check(CLI::Range(1, 1000));
      command->add_flag("--quiet", options->quiet, "No connection log on stderr");
      addConfigOption(command, options->config_path);
      addDetectorOption(command, options->detector);
      command->callback([options, &exit_code] { exit_code = runEmulate(*options); });
    }};

}  // namespace
}  // namespace speedy::cli
