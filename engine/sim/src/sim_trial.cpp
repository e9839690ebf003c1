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

// Rejection sampling gives up after this many draws: a map whose free floor is that small is an
// input error, not something to loop on.
constexpr int kMaxStartPoseDraws = 100000;

// The trial's webcam: the configured one, or with sensor effects when the realism draw has any.
render::SimCamera makeSimCamera(render::LabRenderer& renderer, world::SimWorld& world,
                                const TrialSetup& setup) {
  const render::Lighting lighting =
      setup.lighting == LightingMode::kRandom
          ? render::randomLighting(setup.seed, 0, setup.config.lighting)
          : render::Lighting{};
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

// The in-process simulator: the Box2D world, its rendered camera and in-process vision, judged from
// the world's true pose and contacts.
class SimulatedBackend : public TrialBackend {
 public:
  SimulatedBackend(const TrialSetup& setup, const robot::Pose2D& start)
      : map_(*setup.map),
        owned_renderer_(setup.renderer && !render::changesGeometry(setup.realism.camera) &&
                                render::isNominal(setup.realism.scene)
                            ? nullptr
                            : std::make_unique<render::LabRenderer>(
                                  map_,
                                  robot::CameraModel(render::trueCamera(setup.config.camera,
                                                                        setup.realism.camera)),
                                  setup.realism.scene)),
        world_(map_, start, setup.seed, simConfig(setup.config, map_, setup.realism)),
        base_(world_),
        camera_(
            makeSimCamera(owned_renderer_ ? *owned_renderer_ : *setup.renderer, world_, setup)) {
    if (setup.video_path || setup.on_frame) {
      recording_camera_ =
          std::make_unique<RecordingCamera>(camera_, setup.video_path, setup.on_frame);
    }
    robot::Camera& camera = recording_camera_ ? static_cast<robot::Camera&>(*recording_camera_)
                                              : static_cast<robot::Camera&>(camera_);
    vision_ = std::make_unique<controller::vision::CameraVision>(
        camera, makeDetector(setup.config, setup.detector, map_),
        [this] { return world_.timeS(); });
  }

  robot::RobotBase& base() override { return base_; }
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
  render::SimCamera camera_;
  std::unique_ptr<RecordingCamera> recording_camera_;
  std::unique_ptr<controller::vision::CameraVision> vision_;
};

}  // namespace

robot::Pose2D sampleStartPose(const world::LabMap& map, const world::ReachableFloor& floor,
                              std::uint64_t seed, std::uint64_t index) {
  std::mt19937_64 random = robot::makeRandomStream(seed, "start-pose", index);
  std::uniform_real_distribution<double> x_mm(map.min_pos.x_mm, map.max_pos.x_mm);
  std::uniform_real_distribution<double> y_mm(map.min_pos.y_mm, map.max_pos.y_mm);
  std::uniform_real_distribution<double> heading_deg(-180.0, 180.0);
  for (int draw = 0; draw < kMaxStartPoseDraws; ++draw) {
    const robot::Pose2D pose{x_mm(random), y_mm(random), heading_deg(random)};
    if (floor.contains({pose.x_mm, pose.y_mm}) && world::robotFitsAt(map, pose, kStartMarginMm)) {
      return pose;
    }
  }
  throw std::invalid_argument(map.source + ": no free floor found for a start pose");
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

TrialResult SimTrialRunner::run(const SimTrialConfig& config) {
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
  const std::unique_ptr<TrialBackend> backend = openSimulatedBackend(setup);
  controller::ControllerConfig controller_config = controllerConfig(config.config, config.profile);
  controller_config.map = &map_;
  if (config.start_known) controller_config.known_start = config.start ? config.start : map_.home;
  return runTrial(
      *backend, {std::move(controller_config), config.seed, config.limits, config.keep_trace, {}});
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

}  // namespace speedy::engine
