#pragma once
// A docking trial in simulation: the Box2D base and sonar, the OSMesa camera, in-process vision and
// the docking controller (trial_backend.hpp), on the simulation clock as fast as the CPU allows.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "speedy/controller/profiles.hpp"
#include "speedy/engine/config.hpp"
#include "speedy/engine/realism.hpp"
#include "speedy/engine/trial.hpp"
#include "speedy/engine/trial_backend.hpp"
#include "speedy/render/lighting.hpp"
#include "speedy/world/kidnap.hpp"
#include "speedy/world/lab_map.hpp"
#include "speedy/world/map_mismatch.hpp"
#include "speedy/world/reachable_floor.hpp"
#include "speedy/world/sim_world.hpp"

namespace speedy::render {
class LabRenderer;
}

namespace speedy::engine {

struct SimTrialConfig {
  std::optional<robot::Pose2D> start;  // empty: the map's RobotHome
  std::uint64_t seed = 1;
  controller::Profile profile = controller::Profile::kImproved;
  // Navigate profile: the controller is told the start pose (tracking instead of global
  // localization).
  bool start_known = false;
  controller::vision::DetectorKind detector = controller::vision::DetectorKind::kImproved;
  LightingMode lighting = LightingMode::kNominal;
  // This trial's draw of the real world's departures from the model (nominal: none).
  TrialRealism realism;
  TrialLimits limits;
  bool keep_trace = false;
  // The effective configuration (TrialSetup::config); the controller is controllerConfig(config,
  // profile).
  Config config;
  // When set, every camera frame is written to this video file (MJPG .avi).
  std::optional<std::filesystem::path> video_path;
  // Called after every cycle (TrialSettings::on_cycle); may be empty.
  std::function<void(const controller::CycleRecord&, const TraceRow&)> on_cycle;
  // --kidnap-at: the robot is moved at a time, its odometry unaware.
  std::optional<world::KidnapEvent> kidnap;
  // --map-mismatch: the trial runs in world::mismatchedWorld(map, this); the controller keeps the
  // map.
  std::optional<world::MapMismatch> map_mismatch;
};

// The simulated half of the trial factory (trial_backend.hpp): the Box2D base and sonar, the
// OSMesa camera and in-process vision in `setup.map`. Throws std::invalid_argument for a map
// without a dock or a start pose.
std::unique_ptr<TrialBackend> openSimulatedBackend(const TrialSetup& setup);

// The light a trial of run seed `seed` is rendered in: the nominal one, or under
// LightingMode::kRandom the seed's draw (index 0) from `ranges`. In-process and client trials alike.
render::Lighting trialLighting(LightingMode mode, std::uint64_t seed,
                               const render::RandomLightingRanges& ranges);

// Draws a start pose uniformly over the free floor inside the room (`floor`, usually
// world::reachableFromHome(map); the robot's footprint clear of everything by kStartMarginMm), with
// a uniform heading, from (seed, index) only (world::sampleFreePose). A kidnap pose is drawn the
// same way (world::drawKidnap with this margin).
inline constexpr double kStartMarginMm = world::kStartMarginMm;
robot::Pose2D sampleStartPose(const world::LabMap& map, const world::ReachableFloor& floor,
                              std::uint64_t seed, std::uint64_t index);

// Holds what a worker keeps between trials on one map: the map and its render context (created
// once: an OSMesa context per process), drawing through `camera`.
class SimTrialRunner {
 public:
  explicit SimTrialRunner(world::LabMap map, const robot::CameraModel& camera = {});
  ~SimTrialRunner();
  SimTrialRunner(const SimTrialRunner&) = delete;
  SimTrialRunner& operator=(const SimTrialRunner&) = delete;

  // Wraps a trial's backend before the trial runs on it (`speedy bench trial` times the parts).
  using BackendWrapper =
      std::function<std::unique_ptr<TrialBackend>(std::unique_ptr<TrialBackend>)>;

  // Runs one trial, on `wrap(backend)` when `wrap` is set. Throws std::invalid_argument for a map
  // without a dock or start pose.
  TrialResult run(const SimTrialConfig& config, const BackendWrapper& wrap = {});

  const world::LabMap& map() const { return map_; }

 private:
  world::LabMap map_;
  std::unique_ptr<render::LabRenderer> renderer_;
};

// The batch's trial `index` with `seed`: its start pose, lighting, realism and simulation seed all
// derive from (seed, index), so a record never depends on which worker ran it. `config` is the
// effective configuration, the same for every trial of the batch; `realism` draws from its
// [realism.*] ranges.
SimTrialConfig batchTrialConfig(const world::LabMap& map, const world::ReachableFloor& floor,
                                std::uint64_t seed, std::uint64_t index,
                                controller::Profile profile, LightingMode lighting,
                                const TrialLimits& limits, const Config& config = {},
                                const RealismPlan& realism = {});

// What a trial departs from the lab by, beyond realism: `speedy batch|dock --kidnap-at S` and
// `--map-mismatch`.
struct TrialPerturbations {
  std::optional<double> kidnap_at_s;
  bool map_mismatch = false;
  bool any() const { return kidnap_at_s.has_value() || map_mismatch; }
};
// Draws `perturbations` for trial `index` of a run with `seed` into `trial`: the mismatch
// (world::drawMapMismatch over `floor`, the map's reachable floor), then, in a mismatched world, the
// start pose again on the world's own floor (the robot is put down in the real lab; a pose the moved
// furniture leaves free is usually the map's one), then the kidnap pose on the floor of the world
// the trial runs in.
void drawPerturbations(SimTrialConfig& trial, const world::LabMap& map,
                       const world::ReachableFloor& floor, std::uint64_t seed, std::uint64_t index,
                       const TrialPerturbations& perturbations);

}  // namespace speedy::engine
