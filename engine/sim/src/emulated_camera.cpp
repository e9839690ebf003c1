#include "speedy/engine/emulated_camera.hpp"

#include <exception>

#include "speedy/render/lab_renderer.hpp"
#include "speedy/render/sim_camera.hpp"

namespace speedy::engine {

EmulatedCamera::EmulatedCamera(const world::LabMap& map, const EmulatedPioneer& robot,
                               render::Lighting lighting, robot::CameraModel camera,
                               render::SceneRealism scene, render::SensorEffects effects,
                               std::uint64_t sensor_seed)
    : map_(map),
      robot_(robot),
      lighting_(std::move(lighting)),
      camera_model_(std::move(camera)),
      scene_(std::move(scene)),
      effects_(std::move(effects)),
      sensor_seed_(sensor_seed) {}

EmulatedCamera::~EmulatedCamera() = default;

robot::CameraFrame EmulatedCamera::grab() {
  if (!camera_) {
    try {
      renderer_ = std::make_unique<render::LabRenderer>(map_, camera_model_, scene_);
      camera_ = render::isNominal(effects_)
                    ? std::make_unique<render::SimCamera>(
                          *renderer_, [this] { return robot_.truePose(); },
                          [this] { return robot_.timeS(); }, lighting_)
                    : std::make_unique<render::SimCamera>(
                          *renderer_, [this](double time_s) { return robot_.truePoseAt(time_s); },
                          [this] { return robot_.timeS(); }, lighting_, effects_, sensor_seed_);
    } catch (const std::exception& error) {
      robot::CameraFrame frame;
      frame.error = std::string("cannot render the camera: ") + error.what();
      return frame;
    }
  }
  return camera_->grab();
}

}  // namespace speedy::engine
