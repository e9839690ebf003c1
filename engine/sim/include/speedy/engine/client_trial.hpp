#pragma once
// A batch trial whose controller is an external program: the trial's simulated lab served as
// `speedy emulate` serves it (the Pioneer protocol and the vision server on free loopback ports),
// the client started with those ports, and the outcome judged from ground truth, as for in-process
// trials. The client's own word is the original program's: it sends "2" to the vision server when it
// believes it docked.

#include <filesystem>
#include <string>

#include "speedy/engine/client_process.hpp"
#include "speedy/engine/sim_trial.hpp"
#include "speedy/engine/trial.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::engine {

struct ClientTrialConfig {
  // The client's command line; "{robot_port}" and "{vision_port}" are replaced by the session's
  // ports, which its environment also has (SPEEDY_ROBOT_PORT, SPEEDY_VISION_PORT).
  std::string command;
  double speed = 1.0;  // simulated seconds per real second; must be > 0
  ClientClock clock = ClientClock::kFaketime;
  // Lockstep (hw::PioneerServerConfig::lockstep): each status cycle waits for the client's answer,
  // so the robot runs as fast as the client computes. `speed` and `clock` are then not read: the
  // client runs on the host clock, and a client that keeps its time with it (rather than with the
  // status packets' timer, `speedy dock --status-clock robot`) sees the robot move faster than it.
  bool lockstep = false;
  std::filesystem::path log_path;  // the client's whole output
};

// How long a client may take to end by itself once it has declared docked or the trial has ended,
// before its process group is stopped (real seconds: an ARIA program's disconnect and exit).
inline constexpr double kClientExitGraceS = 2.0;
// How much of the client's output a CLIENT_FAILED record keeps.
inline constexpr std::size_t kClientOutputTailBytes = 2000;

// Runs one trial of `trial` (start, seed, lighting, realism, limits, configuration, detector of the
// vision server; its profile is the client's business) with the client. Outcomes: DOCKED and
// FALSE_DOCK when the client declared docked; CLIENT_FAILED when it ended with a failure status or
// a signal before that (the detail has its exit and the tail of its output); GAVE_UP when it ended
// cleanly without declaring; TIMEOUT at limits.max_time_s of simulated time and STUCK as in-process
// (the client is then stopped). Throws what the session and the client's start throw.
TrialResult runClientTrial(const world::LabMap& map, const SimTrialConfig& trial,
                           const ClientTrialConfig& client);

}  // namespace speedy::engine
