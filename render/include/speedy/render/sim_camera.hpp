#pragma once
// The simulator's webcam: robot::Camera over a LabRenderer. A trial cannot tell it from the real
// camera: each grab() renders the view from the robot's true pose at that moment and stamps it with
// the simulation clock.

#include <cstdint>
#include <functional>
#include <string>

#include "speedy/render/lab_renderer.hpp"
#include "speedy/render/lighting.hpp"
#include "speedy/robot/camera.hpp"

namespace speedy::render {

class SimCamera : public robot::Camera {
 public:
  // `renderer` must outlive the camera and belong to the thread that calls grab(). `true_pose`
  // gives the robot's true pose in the map frame, `clock_s` the simulation time (the
  // RobotStatus::time_s clock); both are called once per grab(). Throws std::invalid_argument when
  // a function is empty or `lighting` does not validate().
  SimCamera(LabRenderer& renderer, std::function<robot::Pose2D()> true_pose,
            std::function<double()> clock_s, const Lighting& lighting = {});

  // Renders the current view. The frame counter (which seeds the sensor noise) advances on every
  // call. A rendering failure gives ok = false and the reason, never an exception.
  robot::CameraFrame grab() override;
  std::string name() const override { return "sim-camera"; }

  // Changes the lighting from the next frame on (validated as in the constructor).
  void setLighting(const Lighting& lighting);
  const Lighting& lighting() const { return lighting_; }
  std::uint64_t framesGrabbed() const { return frame_counter_; }

 private:
  LabRenderer& renderer_;
  std::function<robot::Pose2D()> true_pose_;
  std::function<double()> clock_s_;
  Lighting lighting_;
  std::uint64_t frame_counter_ = 0;
};

}  // namespace speedy::render
