#include "speedy/engine/emulator_session.hpp"

#include <fmt/format.h>

#include "speedy/hw/tcp_stream.hpp"
#include "speedy/render/camera_realism.hpp"
#include "speedy/render/sim_camera.hpp"

namespace speedy::engine {

EmulatorSession::EmulatorSession(const world::LabMap& map, const EmulatorSessionConfig& config)
    : robot_(map, config.start, config.seed, simConfig(config.config, map, config.realism)) {
  hw::PioneerServerConfig server_config;
  server_config.params = config.config.robot;
  server_config.speed_factor = config.speed;
  server_config.lockstep = config.lockstep;
  server_config.max_sessions = config.max_clients;
  server_config.log = config.robot_log;
  server_ = std::make_unique<hw::PioneerServer>(robot_, server_config);
  if (config.robot_port) {
    auto listener = std::make_unique<hw::TcpListener>(config.bind_address, *config.robot_port);
    robot_port_ = listener->port();
    serving_.push_back(listener->describe());
    server_->addListener(std::move(listener));
  }
  if (config.vision_port) {
    camera_ = std::make_unique<EmulatedCamera>(
        map, robot_, config.lighting,
        robot::CameraModel(render::trueCamera(config.config.camera, config.realism.camera)),
        config.realism.scene, config.realism.camera.sensor, render::sensorEffectsSeed(config.seed));
    if (config.on_frame) {
      recording_camera_ =
          std::make_unique<RecordingCamera>(*camera_, std::nullopt, config.on_frame);
    }
    camera_vision_ = std::make_unique<controller::vision::CameraVision>(
        recording_camera_ ? static_cast<robot::Camera&>(*recording_camera_)
                          : static_cast<robot::Camera&>(*camera_),
        makeDetector(config.config, config.detector, map));
    hw::VisionServerConfig vision_config;
    vision_config.bind_address = config.bind_address;
    vision_config.port = *config.vision_port;
    // Fresh enough for a client polling every 100 ms of simulated time.
    vision_config.sample_interval_s = config.speed > 0.0 ? 0.05 / config.speed : 0.0;
    vision_config.log = config.vision_log;
    vision_config.on_finish = config.on_finish;
    vision_ = std::make_unique<hw::VisionServer>(*camera_vision_, vision_config);
    serving_.push_back(fmt::format("vision tcp:{}:{}", config.bind_address, vision_->start()));
  }
}

EmulatorSession::~EmulatorSession() { stop(); }

void EmulatorSession::addLine(std::unique_ptr<hw::ByteStream> line,
                              const std::string& description) {
  serving_.push_back(description);
  server_->addLine(std::move(line));
}

void EmulatorSession::stop() {
  if (vision_) vision_->stop();
}

}  // namespace speedy::engine
