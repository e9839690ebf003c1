#pragma once
// The rendered webcam of the emulated robot: what `speedy emulate` serves through the vision server,
// the lab seen from the emulated robot's true pose at its simulated time. Under `--realism
// randomized` it is the webcam a simulated trial has: drawn through the true (not the believed)
// mount and lens, in the drawn scene, with the drawn sensor effects.

#include <cstdint>
#include <memory>
#include <string>

#include "speedy/engine/emulated_pioneer.hpp"
#include "speedy/render/camera_realism.hpp"
#include "speedy/render/lighting.hpp"
#include "speedy/render/scene_realism.hpp"
#include "speedy/robot/camera.hpp"
#include "speedy/robot/camera_model.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::render {
class LabRenderer;
class SimCamera;
}  // namespace speedy::render

namespace speedy::engine {

// The renderer's OSMesa context belongs to the thread that uses it, so it is made on the first
// grab(), on the caller's thread (the vision server's sampling thread); call grab() from that one
// thread only. A renderer that cannot be made gives frames with ok = false saying why.
class EmulatedCamera : public robot::Camera {
 public:
  // `map` and `robot` must outlive the camera. `camera` is the webcam the frames are drawn
  // through (render::trueCamera of the configured one under realism), `scene` the floor and tape
  // as they are, `effects` the sensor's (render::SimCamera), seeded by `sensor_seed`.
  EmulatedCamera(const world::LabMap& map, const EmulatedPioneer& robot, render::Lighting lighting,
                 robot::CameraModel camera, render::SceneRealism scene = {},
                 render::SensorEffects effects = {}, std::uint64_t sensor_seed = 0);
  ~EmulatedCamera() override;

  robot::CameraFrame grab() override;
  std::string name() const override { return "sim-camera"; }

 private:
  const world::LabMap& map_;
  const EmulatedPioneer& robot_;
  render::Lighting lighting_;
  robot::CameraModel camera_model_;  // the webcam the frames are drawn through
  render::SceneRealism scene_;
  render::SensorEffects effects_;
  std::uint64_t sensor_seed_;
  std::unique_ptr<render::LabRenderer> renderer_;
  std::unique_ptr<render::SimCamera> camera_;
};

}  // namespace speedy::engine
