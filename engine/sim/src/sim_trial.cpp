#include "speedy/engine/sim_trial.hpp"

#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>

#include "speedy/controller/vision/camera_vision.hpp"
#include "speedy/engine/recording_camera.hpp"
#include "speedy/render/lab_renderer.hpp"
#include "speedy/render/sim_camera.hpp"
#include "speedy/robot/random_stream.hpp"

namespace speedy::engine {

namespace {

// The trial's webcam: the configured one, or with sensor effects when the realism draw has any.
render::SimCamera makeSimCamera(render::LabRenderer& renderer, world::SimWorld& world,
                                const TrialSetup& setup) {
  const render::Lighting lighting =
      trialLighting(setup.lighting, setup.seed, setup.config.lighting);
  const render::SensorEffects& effects = setup.realism.camera.sensor;
  if (render::isNominal(effects)) {
    return render::SimCamera(
        renderer, [&world] { return world.truePose(); }, [&world] { return world.timeS(); },
        lighting);
  }
  return render::SimCamera(
      renderer, [&world](double time_s) { return world.truePoseAt(time_s); },
      [&world] { return world.timeS(); }, lighting, effects, render::sensorEffectsSeed(setup.seed));
}

// The camera the trial's frames are rendered through: the configured one as this trial's realism
// draw mounts it.
robot::CameraModel trialCamera(const TrialSetup& setup) {
  return robot::CameraModel(render::trueCamera(setup.config.camera, setup.realism.camera));
}

// A worker's kept renderer, turned to this trial's camera and scene: it then renders as a new
// one of them would, without a new OpenGL context, shaders and their compiled variants (a
// nominal trial's camera and scene are the ones it was made with: nothing changes).
render::LabRenderer& reuse(render::LabRenderer& renderer, const TrialSetup& setup) {
  renderer.setCamera(trialCamera(setup));
  renderer.setScene(setup.realism.scene);
  return renderer;
}

// The simulated base with the kidnapping: at the first status cycle at or after the event's time
// the robot is moved (SimWorld::kidnap), then the cycle runs.
class KidnappedBase : public robot::RobotBase {
 public:
  KidnappedBase(world::SimWorld& world, robot::RobotBase& base, const world::KidnapEvent& event)
      : world_(world), base_(base), event_(event) {}

  robot::StatusUpdate nextStatus() override {
    if (event_ && world_.timeS() >= event_->at_s) {
      world_.kidnap(event_->pose);
      event_.reset();
    }
    return base_.nextStatus();
  }
  void send(const robot::MotionCommand& command) override { base_.send(command); }
  std::string name() const override { return base_.name(); }

 private:
  world::SimWorld& world_;
  robot::RobotBase& base_;
  std::optional<world::KidnapEvent> event_;
};

// The in-process simulator: the Box2D world, its rendered camera and in-process vision, judged from
// the world's true pose and contacts. A mismatched world (setup.world_map) is drawn by a renderer of
// its own: the worker's kept one shows the map.
class SimulatedBackend : public TrialBackend {
 public:
  SimulatedBackend(const TrialSetup& setup, const robot::Pose2D& start)
      : map_(setup.world_map ? *setup.world_map : *setup.map),
        owned_renderer_(setup.renderer && !setup.world_map
                            ? nullptr
                            : std::make_unique<render::LabRenderer>(map_, trialCamera(setup),
                                                                    setup.realism.scene)),
        world_(map_, start, setup.seed, simConfig(setup.config, map_, setup.realism)),
        base_(world_),
        camera_(makeSimCamera(owned_renderer_ ? *owned_renderer_ : reuse(*setup.renderer, setup),
                              world_, setup)) {
    if (setup.video_path || setup.on_frame) {
      recording_camera_ =
          std::make_unique<RecordingCamera>(camera_, setup.video_path, setup.on_frame);
    }
    robot::Camera& camera = recording_camera_ ? static_cast<robot::Camera&>(*recording_camera_)
                                              : static_cast<robot::Camera&>(camera_);
    vision_ = std::make_unique<controller::vision::CameraVision>(
        camera, makeDetector(setup.config, setup.detector, map_),
        [this] { return world_.timeS(); });
    if (setup.kidnap)
      kidnapped_base_ = std::make_unique<KidnappedBase>(world_, base_, *setup.kidnap);
  }

  robot::RobotBase& base() override {
    return kidnapped_base_ ? static_cast<robot::RobotBase&>(*kidnapped_base_) : base_;
  }
  controller::VisionSource& vision() override { return *vision_; }
  TruthFn truth() override {
    return [this]() -> std::optional<TruthSample> {
      const std::array<bool, 2> stops = world_.endStopsTouched();
      return TruthSample{world_.truePose(), world_.contactsTouched(), stops[0] && stops[1]};
    };
  }
  const world::DockStation* dock() const override { return &*map_.dock; }

 private:
  const world::LabMap& map_;
  std::unique_ptr<render::LabRenderer> owned_renderer_;
  world::SimWorld world_;
  world::SimRobotBase base_;
  std::unique_ptr<KidnappedBase> kidnapped_base_;
  render::SimCamera camera_;
  std::unique_ptr<RecordingCamera> recording_camera_;
  std::unique_ptr<controller::vision::CameraVision> vision_;
};

}  // namespace

robot::Pose2D sampleStartPose(const world::LabMap& map, const world::ReachableFloor& floor,
                              std::uint64_t seed, std::uint64_t index) {
  std::mt19937_64 random = robot::makeRandomStream(seed, "start-pose", index);
  return world::sampleFreePose(map, floor, kStartMarginMm, random, "a start pose");
}

render::Lighting trialLighting(LightingMode mode, std::uint64_t seed,
                               const render::RandomLightingRanges& ranges) {
  return mode == LightingMode::kRandom ? render::randomLighting(seed, 0, ranges)
                                       : render::Lighting{};
}

std::unique_ptr<TrialBackend> openSimulatedBackend(const TrialSetup& setup) {
  if (!setup.map) throw std::invalid_argument("a simulated trial needs a map");
  const world::LabMap& map = *setup.map;
  if (!map.dock) throw std::invalid_argument(map.source + ": the map has no docking station");
  const std::optional<robot::Pose2D> start = setup.start ? setup.start : map.home;
  if (!start) {
    throw std::invalid_argument(map.source + ": no start pose given and the map has no RobotHome");
  }
  return std::make_unique<SimulatedBackend>(setup, *start);
}

SimTrialRunner::SimTrialRunner(world::LabMap map, const robot::CameraModel& camera)
    : map_(std::move(map)), renderer_(std::make_unique<render::LabRenderer>(map_, camera)) {}

SimTrialRunner::~SimTrialRunner() = default;

TrialResult SimTrialRunner::run(const SimTrialConfig& config, const BackendWrapper& wrap) {
  TrialSetup setup;
  setup.map = &map_;
  setup.start = config.start;
  setup.seed = config.seed;
  setup.lighting = config.lighting;
  setup.realism = config.realism;
  setup.detector = config.detector;
  setup.config = config.config;
  setup.video_path = config.video_path;
  setup.renderer = renderer_.get();
  setup.kidnap = config.kidnap;
  std::optional<world::LabMap> world_map;
  if (config.map_mismatch) {
    world_map = world::mismatchedWorld(map_, *config.map_mismatch);
    setup.world_map = &*world_map;
  }
  std::unique_ptr<TrialBackend> backend = openSimulatedBackend(setup);
  if (wrap) backend = wrap(std::move(backend));
  controller::ControllerConfig controller_config = controllerConfig(config.config, config.profile);
  controller_config.map = &map_;
  if (config.start_known) controller_config.known_start = config.start ? config.start : map_.home;
  return runTrial(*backend, {std::move(controller_config), config.seed, config.limits,
                             config.keep_trace, config.on_cycle});
}

SimTrialConfig batchTrialConfig(const world::LabMap& map, const world::ReachableFloor& floor,
                                std::uint64_t seed, std::uint64_t index,
                                controller::Profile profile, LightingMode lighting,
                                const TrialLimits& limits, const Config& effective_config,
                                const RealismPlan& realism) {
  SimTrialConfig config;
  config.config = effective_config;
  config.start = sampleStartPose(map, floor, seed, index);
  config.seed = robot::deriveSeed(seed, "trial", index);
  config.profile = profile;
  config.lighting = lighting;
  config.realism = drawTrialRealism(realism, effective_config.realism, config.seed, index);
  config.limits = limits;
  return config;
}

void drawPerturbations(SimTrialConfig& trial, const world::LabMap& map,
                       const world::ReachableFloor& floor, std::uint64_t seed, std::uint64_t index,
                       const TrialPerturbations& perturbations) {
  std::optional<world::LabMap> world_map;
  std::optional<world::ReachableFloor> world_floor;
  if (perturbations.map_mismatch) {
    trial.map_mismatch = world::drawMapMismatch(map, floor, seed, index);
    world_map = world::mismatchedWorld(map, *trial.map_mismatch);
    world_floor = world::reachableFromHome(*world_map);
    trial.start = sampleStartPose(*world_map, *world_floor, seed, index);
  }
  if (perturbations.kidnap_at_s) {
    trial.kidnap =
        world::drawKidnap(world_map ? *world_map : map, world_floor ? *world_floor : floor,
                          *perturbations.kidnap_at_s, seed, index);
  }
}

}  // namespace speedy::engine
