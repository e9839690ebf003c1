#pragma once
// The hardware-in-the-loop switch: the same controller and vision objects as a simulated trial, with
// the robot base, the camera and the vision chosen by spec once, at start-up.
//
//   robot:  sim | serial:/dev/ttyUSB0[@BAUD] | tcp:HOST:PORT   (a Pioneer, or `speedy emulate`)
//   camera: sim | v4l2:/dev/videoN | file:PATH                 (used by --vision inproc)
//   vision: inproc | tcp:HOST:PORT                             (the vision server, port 20000)

#include <optional>
#include <string>

#include "speedy/controller/profiles.hpp"
#include "speedy/engine/trial.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::engine {

struct BackendSpec {
  std::string robot = "sim";
  std::string camera = "sim";
  std::string vision = "inproc";

  bool allSimulated() const { return robot == "sim" && camera == "sim" && vision == "inproc"; }
};

// Throws std::invalid_argument naming the flag for a combination that cannot work (e.g. the simulated
// camera with a real robot: the camera would not see what the robot sees).
void validate(const BackendSpec& spec);

struct HardwareTrialConfig {
  BackendSpec backends;
  controller::Profile profile = controller::Profile::kImproved;
  TrialLimits limits;
  bool keep_trace = false;
};

// Runs the controller against a robot that is not the in-process simulator. Against `speedy emulate`
// (it answers SIM_STAT) the outcome is judged from the emulator's true pose and `map`'s dock (give
// the map the emulator runs); on a real robot the result is the controller's own verdict, marked
// unverified. Throws hw::ConnectError when the robot cannot be reached.
TrialResult runHardwareTrial(const HardwareTrialConfig& config, const world::LabMap* map);

}  // namespace speedy::engine
