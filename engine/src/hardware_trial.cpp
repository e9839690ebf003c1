#include "speedy/engine/hardware_trial.hpp"

#include <functional>
#include <memory>
#include <stdexcept>

#include "speedy/controller/vision/camera_vision.hpp"
#include "speedy/engine/recording_camera.hpp"
#include "speedy/hw/capture_camera.hpp"
#include "speedy/hw/host_clock.hpp"
#include "speedy/hw/robot_link.hpp"
#include "speedy/hw/shutdown_signal.hpp"
#include "speedy/hw/vision_client.hpp"

namespace speedy::engine {

namespace {

// How long the first SIM_STAT may take to tell an emulator from a real Pioneer (which ignores it),
// and how long each later one may take.
constexpr double kSimStatProbeS = 0.5;
constexpr double kSimStatQueryS = 0.3;

class RobotBackend : public TrialBackend {
 public:
  RobotBackend(const BackendSpec& spec, const TrialSetup& setup) {
    // Ctrl-C or a kill then stops the robot, disables the motors and closes the connection.
    hw::installShutdownHandlers();
    const hw::PioneerClientConfig link = pioneerClientConfig(setup.config);
    robot_ = hw::connectPioneer(spec.robot.text, link);
    // The vision's replies are stamped on the clock the statuses are on, so that their age is true.
    std::function<double()> clock = &hw::hostClockS;
    if (link.status_clock == hw::StatusClock::kRobotTimer) {
      clock = [robot = robot_.get()] { return robot->statusClockS(); };
    }
    if (spec.vision.kind == VisionSpec::Kind::kInProcess) {
      camera_ = hw::openCamera(spec.camera.text);
      if (setup.video_path || setup.on_frame) {
        recording_camera_ =
            std::make_unique<RecordingCamera>(*camera_, setup.video_path, setup.on_frame);
      }
      vision_ = std::make_unique<controller::vision::CameraVision>(
          recording_camera_ ? *recording_camera_ : *camera_,
          makeDetector(setup.config, setup.detector, setup.map ? *setup.map : world::LabMap{}),
          clock);
    } else {
      if (setup.video_path) {
        throw std::invalid_argument(
            "--video needs the camera in this process (--vision inproc): a vision server keeps its "
            "frames");
      }
      hw::VisionClientConfig client = setup.config.link.vision;
      client.host = spec.vision.host;
      client.port = spec.vision.port;
      client.clock = clock;
      vision_ = std::make_unique<hw::VisionClient>(client);
    }
    // Only a simulator answers SIM_STAT; a real Pioneer ignores it.
    emulated_ = robot_->querySimStat(kSimStatProbeS).has_value();
    const world::LabMap* map = setup.map;
    dock_ = emulated_ && map && map->dock ? &*map->dock : nullptr;
  }

  robot::RobotBase& base() override { return *robot_; }
  controller::VisionSource& vision() override { return *vision_; }
  TruthFn truth() override {
    if (!emulated_) return {};
    return [this]() -> std::optional<TruthSample> {
      const std::optional<hw::SimStat> stat = robot_->querySimStat(kSimStatQueryS);
      if (!stat) return std::nullopt;
      return TruthSample{stat->true_pose, std::nullopt, std::nullopt};
    };
  }
  const world::DockStation* dock() const override { return dock_; }
  bool interrupted() const override { return hw::shutdownRequested(); }
  void endSession(bool controller_declared_docked) override {
    if (controller_declared_docked) vision_->endSession();
    robot_->shutdown();
  }

 private:
  std::unique_ptr<hw::PioneerClient> robot_;
  std::unique_ptr<robot::Camera> camera_;
  std::unique_ptr<RecordingCamera> recording_camera_;
  std::unique_ptr<controller::VisionSource> vision_;
  bool emulated_ = false;
  const world::DockStation* dock_ = nullptr;
};

}  // namespace

std::unique_ptr<TrialBackend> openRobotBackend(const BackendSpec& spec, const TrialSetup& setup) {
  if (spec.robot.kind == RobotSpec::Kind::kSim) {
    throw std::invalid_argument("--robot sim is the in-process simulator, not a robot link");
  }
  return std::make_unique<RobotBackend>(spec, setup);
}

}  // namespace speedy::engine
