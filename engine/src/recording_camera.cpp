#include "speedy/engine/recording_camera.hpp"

#include <stdexcept>

namespace speedy::engine {

namespace {

// The controller asks for a frame every cycle (0.1 s), so the video plays at the robot's pace.
constexpr double kVideoFramesPerS = 10.0;

}  // namespace

RecordingCamera::RecordingCamera(robot::Camera& camera,
                                 const std::optional<std::filesystem::path>& video_path,
                                 std::function<void(const robot::CameraFrame&)> on_frame)
    : camera_(camera), on_frame_(std::move(on_frame)) {
  if (!video_path) return;
  video_.open(video_path->string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kVideoFramesPerS,
              cv::Size(robot::kImageWidthPx, robot::kImageHeightPx));
  if (!video_.isOpened()) throw std::runtime_error("cannot write video " + video_path->string());
}

robot::CameraFrame RecordingCamera::grab() {
  robot::CameraFrame frame = camera_.grab();
  if (frame.ok && video_.isOpened()) video_.write(frame.image_bgr);
  if (on_frame_) on_frame_(frame);
  return frame;
}

}  // namespace speedy::engine
