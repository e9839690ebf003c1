#pragma once
// `speedy view`: simulated docking trials run live for the viewer's page (view_server.hpp), one
// after another, paced against the wall clock and steered from the page: pause, single step, speed
// (1x .. as fast as possible), restart with a new seed, drop the robot at a pose, switch lighting
// and realism. A restart or a change ends the running trial (its outcome INTERRUPTED) and starts
// the next one; a trial that ends by itself waits for the next restart.

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "speedy/controller/profiles.hpp"
#include "speedy/engine/config.hpp"
#include "speedy/engine/realism.hpp"
#include "speedy/engine/run_pace.hpp"
#include "speedy/engine/trial_backend.hpp"
#include "speedy/engine/view_server.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::engine {

struct LiveSimulationSettings {
  std::string map_path;  // as given, for the page's title
  controller::Profile profile = controller::Profile::kImproved;
  bool start_known = false;
  controller::vision::DetectorKind detector = controller::vision::DetectorKind::kImproved;
  std::uint64_t seed = 1;
  LightingMode lighting = LightingMode::kNominal;
  RealismMode realism = RealismMode::kNominal;
  std::optional<robot::Pose2D> start;  // empty: the map's RobotHome
  double max_time_s = 600.0;
  // Simulated seconds per wall-clock second; 0: as fast as the CPU allows.
  double speed = 1.0;
  bool paused = false;  // start paused (the first cycle is shown)
  Config config;        // the effective configuration
};

class LiveSimulation {
 public:
  // Serves the page on `address` at once. Throws std::invalid_argument for a map without a dock or
  // a start pose, std::runtime_error when the address cannot be bound.
  LiveSimulation(const world::LabMap& map, LiveSimulationSettings settings,
                 const ListenAddress& address);
  ~LiveSimulation();
  LiveSimulation(const LiveSimulation&) = delete;
  LiveSimulation& operator=(const LiveSimulation&) = delete;

  std::string url() const;
  // Runs trials until `stop` returns true (checked every cycle and while waiting; Ctrl-C) or, when
  // `max_trials` > 0, that many trials have ended.
  void run(const std::function<bool()>& stop, int max_trials = 0);

  // The page's controls: pause, resume, step, speed (x=N or max), restart (seed=S, default the next
  // seed), drop (x, y in mm, heading in deg), lighting (mode=nominal|random), realism
  // (mode=nominal|randomized). Throws std::invalid_argument naming a bad parameter.
  ControlReply control(const std::string& command,
                       const std::map<std::string, std::string>& params);

 private:
  // Called by the trial after every cycle: publishes it, then waits as pause and speed say.
  void afterCycle(const controller::CycleRecord& record, const TraceRow& row,
                  const robot::RobotStatus& status);
  nlohmann::json controlJson() const;  // with mutex_ held
  void publishControl();               // takes mutex_
  ControlReply restartWith(std::unique_lock<std::mutex>& lock, const std::string& why);

  const world::LabMap& map_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  LiveSimulationSettings settings_;  // what the next trial runs with
  bool restart_ = false;             // end the running trial, start the next
  int trial_ = 0;                    // trials started
  double sim_time_s_ = 0.0;
  bool running_ = false;  // a trial is running (not waiting for a restart)
  std::string last_outcome_;
  RunPace pace_;                // pause, step and speed; the settings' are only where it starts
  std::function<bool()> stop_;  // run()'s, for the waits
  std::unique_ptr<ViewServer> server_;
};

}  // namespace speedy::engine
