#pragma once
// The simulated Speedy served over the wire: the emulated robot behind the Pioneer protocol server
// (TCP, and any other line such as a pseudo-terminal) and, when asked, its rendered webcam behind the
// vision server. What `speedy emulate` serves, and what a batch serves each external client trial.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "speedy/controller/vision/camera_vision.hpp"
#include "speedy/controller/vision/detector.hpp"
#include "speedy/engine/config.hpp"
#include "speedy/engine/emulated_camera.hpp"
#include "speedy/engine/emulated_pioneer.hpp"
#include "speedy/engine/realism.hpp"
#include "speedy/engine/recording_camera.hpp"
#include "speedy/hw/pioneer_server.hpp"
#include "speedy/hw/vision_server.hpp"
#include "speedy/render/lighting.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::engine {

struct EmulatorSessionConfig {
  robot::Pose2D start;
  std::uint64_t seed = 1;
  render::Lighting lighting;
  // The real world's departures from the model (drawTrialRealism): the robot's, the webcam's as it
  // really is (the detector keeps believing the configured one) and the scene's.
  TrialRealism realism;
  Config config;  // the effective configuration
  controller::vision::DetectorKind detector = controller::vision::DetectorKind::kImproved;
  double speed = 1.0;  // simulated seconds per real second; 0: unpaced
  // Each status cycle waits for the clients' answers (hw::PioneerServerConfig::lockstep).
  bool lockstep = false;
  std::string bind_address = "127.0.0.1";
  std::optional<int> robot_port;  // the Pioneer protocol's TCP port (0: any free one); none: no TCP
  std::optional<int> vision_port;  // the vision server's port (0: any free one); none: no camera
  int max_clients = hw::PioneerServerConfig{}.max_sessions;
  // One line per connection event of the robot server, of the vision server; may be empty.
  std::function<void(const std::string&)> robot_log;
  std::function<void(const std::string&)> vision_log;
  // Runs on the vision server's network thread when a client sends "2" (it believes it docked).
  std::function<void()> on_finish;
  // Sees every camera frame the vision server grabs, on its thread (the live viewer); may be empty.
  std::function<void(const robot::CameraFrame&)> on_frame;
};

class EmulatorSession {
 public:
  // Builds the robot and binds the ports; the vision server is running when this returns. Throws
  // what world::SimWorld, hw::TcpListener and hw::VisionServer::start throw (a port in use...).
  EmulatorSession(const world::LabMap& map, const EmulatorSessionConfig& config);
  ~EmulatorSession();
  EmulatorSession(const EmulatorSession&) = delete;
  EmulatorSession& operator=(const EmulatorSession&) = delete;

  // One more line served for the session's life (the pseudo-terminal master).
  void addLine(std::unique_ptr<hw::ByteStream> line, const std::string& description);
  // One more thing to list in serving() (the viewer's address).
  void addServing(const std::string& description) { serving_.push_back(description); }

  hw::PioneerServer& server() { return *server_; }
  EmulatedPioneer& robot() { return robot_; }
  const EmulatedPioneer& robot() const { return robot_; }
  // The bound ports; 0 where the session serves none.
  int robotPort() const { return robot_port_; }
  int visionPort() const { return vision_ ? vision_->port() : 0; }
  // What it serves, one description each ("tcp:127.0.0.1:8101", "vision tcp:127.0.0.1:20000").
  const std::vector<std::string>& serving() const { return serving_; }

  // Stops the vision server (the robot server stops serving when it is no longer cycled).
  void stop();

 private:
  EmulatedPioneer robot_;
  std::unique_ptr<hw::PioneerServer> server_;
  std::unique_ptr<EmulatedCamera> camera_;
  std::unique_ptr<RecordingCamera> recording_camera_;
  std::unique_ptr<controller::vision::CameraVision> camera_vision_;
  std::unique_ptr<hw::VisionServer> vision_;
  int robot_port_ = 0;
  std::vector<std::string> serving_;
};

}  // namespace speedy::engine
