#pragma once
// A camera in front of another that hands every frame it grabs to a video file and to a frame hook
// (either may be absent), so that the recording and the live viewer see exactly what the vision saw:
// the simulated webcam and a real one alike.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <opencv2/videoio.hpp>

#include "speedy/robot/camera.hpp"

namespace speedy::engine {

class RecordingCamera : public robot::Camera {
 public:
  // `camera` must outlive this object. Throws std::runtime_error naming `video_path` when it cannot
  // be written (an MJPG .avi at the controller's 10 frames per second).
  RecordingCamera(robot::Camera& camera, const std::optional<std::filesystem::path>& video_path,
                  std::function<void(const robot::CameraFrame&)> on_frame);
  robot::CameraFrame grab() override;
  std::string name() const override { return camera_.name(); }

 private:
  robot::Camera& camera_;
  cv::VideoWriter video_;
  std::function<void(const robot::CameraFrame&)> on_frame_;
};

}  // namespace speedy::engine
