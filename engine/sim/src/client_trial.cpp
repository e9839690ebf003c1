#include "speedy/engine/client_trial.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "speedy/engine/emulator_session.hpp"
#include "speedy/render/lighting.hpp"

namespace speedy::engine {

namespace {

TruthSample truthOf(const EmulatedPioneer& robot) {
  return robot.withWorld([](const world::SimWorld& world) {
    const std::array<bool, 2> stops = world.endStopsTouched();
    return TruthSample{world.truePose(), world.contactsTouched(), stops[0] && stops[1]};
  });
}

// Waits up to `grace_s` for the client to end by itself, then stops its process group.
ClientExit endClient(ClientProcess& process, double grace_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  while (!process.poll() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return process.stop();
}

}  // namespace

TrialResult runClientTrial(const world::LabMap& map, const SimTrialConfig& trial,
                           const ClientTrialConfig& client) {
  if (!client.lockstep && !(client.speed > 0.0)) {
    throw std::invalid_argument("a client trial needs a speed > 0 (the client runs in real time)");
  }
  if (!map.dock) throw std::invalid_argument(map.source + ": the map has no docking station");
  if (!trial.start && !map.home) {
    throw std::invalid_argument(map.source + ": no start pose given and the map has no RobotHome");
  }
  const auto wall_start = std::chrono::steady_clock::now();
  std::atomic<bool> declared_docked{false};
  // Where the robot was when the claim came (the vision server's thread): the robot is judged
  // there, as the in-process trial judges it in the cycle its controller declares, not after the
  // client has stopped pushing and let go of the end stops.
  std::atomic<const EmulatedPioneer*> claimed_robot{nullptr};
  std::mutex claim_mutex;
  std::optional<TruthSample> truth_at_claim;
  EmulatorSessionConfig session_config;
  session_config.start = trial.start.value_or(map.home.value_or(robot::Pose2D{}));
  session_config.seed = trial.seed;
  session_config.lighting = trialLighting(trial.lighting, trial.seed, trial.config.lighting);
  session_config.realism = trial.realism;
  session_config.config = trial.config;
  session_config.detector = trial.detector;
  // In lockstep the vision server renders every request afresh (no pace to sample at).
  session_config.speed = client.lockstep ? 0.0 : client.speed;
  session_config.lockstep = client.lockstep;
  session_config.robot_port = 0;
  session_config.vision_port = 0;
  session_config.max_clients = 1;
  session_config.on_finish = [&] {
    if (const EmulatedPioneer* robot = claimed_robot.load()) {
      std::lock_guard<std::mutex> lock(claim_mutex);
      if (!truth_at_claim) truth_at_claim = truthOf(*robot);
    }
    declared_docked = true;
  };
  EmulatorSession session(map, session_config);
  claimed_robot = &session.robot();

  ClientLaunch launch;
  launch.arguments = clientArguments(client.command, session.robotPort(), session.visionPort());
  launch.robot_port = session.robotPort();
  launch.vision_port = session.visionPort();
  launch.clock = client.lockstep ? ClientClock::kHost : client.clock;
  launch.speed = client.lockstep ? 1.0 : client.speed;
  launch.log_path = client.log_path;
  ClientProcess process(launch);

  TrialResult result;
  const EmulatedPioneer& robot = session.robot();
  TruthSample truth = truthOf(robot);
  result.start_pose = truth.pose;
  robot::Pose2D stuck_anchor = truth.pose;
  const double start_time_s = robot.timeS();
  double stuck_anchor_time_s = start_time_s;
  const auto failure = [&](const ClientExit& exit) {
    return fmt::format("the client ended with {} before declaring docked; its last output:\n{}",
                       exit.describe(), fileTail(client.log_path, kClientOutputTailBytes));
  };
  bool judged_by_claim = false;
  while (true) {
    session.server().runCycle();
    const TruthSample now = truthOf(robot);
    result.path_length_mm +=
        std::hypot(now.pose.x_mm - truth.pose.x_mm, now.pose.y_mm - truth.pose.y_mm);
    truth = now;
    result.sim_time_s = robot.timeS() - start_time_s;
    if (std::hypot(now.pose.x_mm - stuck_anchor.x_mm, now.pose.y_mm - stuck_anchor.y_mm) >
        kStuckRadiusMm) {
      stuck_anchor = now.pose;
      stuck_anchor_time_s = robot.timeS();
    }
    if (declared_docked) {
      judged_by_claim = true;
      break;
    }
    if (const std::optional<ClientExit> exit = process.poll()) {
      if (declared_docked) {
        judged_by_claim = true;
      } else if (!exit->ok()) {
        result.outcome = Outcome::kClientFailed;
        result.detail = failure(*exit);
      } else {
        result.outcome = Outcome::kGaveUp;
        result.detail = "the client ended (exit status 0) without declaring docked";
      }
      break;
    }
    const bool never_connected = session.server().stats().sessions_opened == 0;
    const std::string connection =
        never_connected ? " (the client never opened the robot: no SYNC and OPEN handshake)" : "";
    if (result.sim_time_s >= trial.limits.max_time_s) {
      result.outcome = Outcome::kTimeout;
      result.detail = "no docking within the time cap" + connection;
      break;
    }
    if (robot.timeS() - stuck_anchor_time_s >= trial.limits.stuck_after_s) {
      result.outcome = Outcome::kStuck;
      result.detail = fmt::format("the robot stayed within {:.0f} mm for {:.0f} s{}",
                                  kStuckRadiusMm, trial.limits.stuck_after_s, connection);
      break;
    }
  }
  if (judged_by_claim) {
    {
      std::lock_guard<std::mutex> lock(claim_mutex);
      if (truth_at_claim) truth = *truth_at_claim;
    }
    result.controller_declared_docked = true;
    result.outcome = isDocked(*map.dock, truth) ? Outcome::kDocked : Outcome::kFalseDock;
    result.detail = result.outcome == Outcome::kDocked
                        ? "in the station against both end stops"
                        : "the client declared docked outside the station";
    if (result.outcome == Outcome::kDocked) result.time_to_dock_s = result.sim_time_s;
  }
  endClient(process, kClientExitGraceS);
  session.stop();

  result.final_pose = truth.pose;
  const DockError error = dockError(*map.dock, truth.pose);
  result.lateral_error_mm = error.lateral_mm;
  result.heading_error_deg = error.heading_deg;
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace speedy::engine
