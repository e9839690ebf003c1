#pragma once
// The composition root of a trial: one factory turns a BackendSpec into the robot base, the vision
// source and the ground truth (where the backend knows it), and one function runs the docking loop
// on whatever it made: the in-process simulator, `speedy emulate` or the real Pioneer.
//
// The factory is in the engine's robot part (speedy_engine), which never links the simulator: the
// simulated backend is in the simulation part (speedy_engine_sim, sim_trial.hpp), which a `speedy`
// built with it registers here (registerSimulator, from engine/cli/simulated_backend.cpp). The
// robot-only build (SPEEDY_WITH_SIM=OFF) has none, and refuses --robot sim.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include "speedy/controller/profiles.hpp"
#include "speedy/controller/vision_types.hpp"
#include "speedy/engine/backend_spec.hpp"
#include "speedy/engine/config.hpp"
#include "speedy/engine/realism.hpp"
#include "speedy/engine/trial.hpp"
#include "speedy/robot/camera.hpp"
#include "speedy/world/kidnap.hpp"
#include "speedy/world/lab_map.hpp"
#include "speedy/world/reachable_floor.hpp"

namespace speedy::render {
class LabRenderer;
}

namespace speedy::engine {

enum class LightingMode { kNominal, kRandom };
LightingMode parseLightingMode(const std::string& text);  // "nominal" | "random"
std::string toString(LightingMode mode);

// What the robot, vision and truth of one trial are made of.
class TrialBackend {
 public:
  virtual ~TrialBackend() = default;
  virtual robot::RobotBase& base() = 0;
  virtual controller::VisionSource& vision() = 0;
  // Empty where nothing can tell the truth (a real robot): the controller's verdict then stands,
  // marked unverified.
  virtual TruthFn truth() = 0;
  // The dock the truth is judged against; null without truth.
  virtual const world::DockStation* dock() const = 0;
  // True once the run was asked to stop (Ctrl-C on hardware), and what stopped it.
  virtual bool interrupted() const { return false; }
  virtual std::string interruptionDetail() const {
    return "interrupted (SIGINT/SIGTERM): the robot was stopped";
  }
  // After the loop: closes the link, and, when the controller declared docked, first tells the
  // vision program so ("2", as the original program did then and only then).
  virtual void endSession(bool /*controller_declared_docked*/) {}
};

// The inputs of a trial. The simulator uses them all; the robot backends use `map` (to judge the
// emulator's true pose) and `config` (the links' timings, the detector).
struct TrialSetup {
  // The lab. The simulator runs in it; against `speedy emulate` its dock judges the emulator's true
  // pose (give the map the emulator runs).
  const world::LabMap* map = nullptr;
  std::optional<robot::Pose2D> start;  // empty: the map's RobotHome
  std::uint64_t seed = 1;              // the simulation's and the controller's random streams
  LightingMode lighting = LightingMode::kNominal;
  // The simulator's departures from the model for this trial (nominal: none).
  TrialRealism realism;
  // The detector of the in-process vision (a vision server over TCP runs its own).
  controller::vision::DetectorKind detector = controller::vision::DetectorKind::kImproved;
  // The effective configuration: the simulator (simConfig), the detector, the lighting ranges of
  // LightingMode::kRandom, the robot and vision links' timings.
  Config config;
  // When set, every camera frame is written to this video file (MJPG .avi); only a camera in this
  // process has frames (not a vision server's).
  std::optional<std::filesystem::path> video_path;
  // When set, sees every camera frame the vision grabs, before the detector does (the live viewer).
  std::function<void(const robot::CameraFrame&)> on_frame;
  // The simulator only: the lab it builds when that is not `map`, the controller's
  // (--map-mismatch: world::mismatchedWorld); null: `map`.
  const world::LabMap* world_map = nullptr;
  // The simulator only: the robot picked up and put down at a time, its odometry unaware
  // (--kidnap-at).
  std::optional<world::KidnapEvent> kidnap;
  // The render context to draw the simulated camera with (a worker keeps one across trials: one
  // OSMesa context per process); null makes one for this trial.
  render::LabRenderer* renderer = nullptr;
};

// Opens the backends `spec` names. Throws std::invalid_argument for a simulated trial on a map
// without a dock or a start pose or in a robot-only build, hw::ConnectError when the robot cannot
// be reached and hw::CameraError when the camera cannot be opened.
std::unique_ptr<TrialBackend> openTrialBackend(const BackendSpec& spec, const TrialSetup& setup);

// The hardware half of the factory (hardware_trial.hpp).
std::unique_ptr<TrialBackend> openRobotBackend(const BackendSpec& spec, const TrialSetup& setup);

// The simulated half, as the simulation part provides it (sim_trial.hpp).
struct SimulatorHooks {
  // openSimulatedBackend: the factory's simulated half.
  std::unique_ptr<TrialBackend> (*open)(const TrialSetup& setup) = nullptr;
  // sampleStartPose: a start pose on the free floor (`speedy dock --start random`).
  robot::Pose2D (*sample_start)(const world::LabMap& map, const world::ReachableFloor& floor,
                                std::uint64_t seed, std::uint64_t index) = nullptr;
};
// Called once, before main(), by the `speedy` built with the simulator.
void registerSimulator(const SimulatorHooks& hooks);
// The registered hooks. Throws std::invalid_argument saying that this is the robot-only build when
// none were registered.
const SimulatorHooks& simulator();

struct TrialSettings {
  // The controller (controllerConfig() of the effective configuration); its random_seed is not
  // read: it derives from `seed`.
  controller::ControllerConfig controller;
  std::uint64_t seed = 1;
  TrialLimits limits;
  bool keep_trace = false;
  // LoopOptions::on_cycle: called after every cycle (the live viewer); may be empty.
  std::function<void(const controller::CycleRecord&, const TraceRow&)> on_cycle;
};

// The one trial loop: a docking controller on `backend` until it finishes, the link is lost, the
// run is interrupted, the robot is stuck or time runs out; then the vision session is ended.
TrialResult runTrial(TrialBackend& backend, const TrialSettings& settings);

}  // namespace speedy::engine
