#include "speedy/render/sim_camera.hpp"

#include <exception>
#include <stdexcept>
#include <utility>

namespace speedy::render {

SimCamera::SimCamera(LabRenderer& renderer, std::function<robot::Pose2D()> true_pose,
                     std::function<double()> clock_s, const Lighting& lighting)
    : renderer_(renderer), true_pose_(std::move(true_pose)), clock_s_(std::move(clock_s)) {
  if (!true_pose_ || !clock_s_) {
    throw std::invalid_argument("SimCamera needs both a true-pose and a clock function");
  }
  setLighting(lighting);
}

void SimCamera::setLighting(const Lighting& lighting) {
  validate(lighting);
  lighting_ = lighting;
}

robot::CameraFrame SimCamera::grab() {
  robot::CameraFrame frame;
  const std::uint64_t frame_index = frame_counter_++;
  frame.captured_at_s = clock_s_();
  try {
    frame.image_bgr = renderer_.render(true_pose_(), lighting_, frame_index, false).image_bgr;
    frame.ok = true;
  } catch (const std::exception& error) {
    frame.ok = false;
    frame.error = std::string("sim-camera: ") + error.what();
  }
  return frame;
}

}  // namespace speedy::render
