#include "speedy/engine/emulated_camera.hpp"

#include <exception>

#include "speedy/render/lab_renderer.hpp"
#include "speedy/render/sim_camera.hpp"

namespace speedy::engine {

EmulatedCamera::EmulatedCamera(const world::LabMap& map, const EmulatedPioneer& robot,
                               render::Lighting lighting, robot::CameraModel camera)
    : map_(map), robot_(robot), lighting_(std::move(lighting)), camera_model_(std::move(camera)) {}

EmulatedCamera::~EmulatedCamera() = default;

robot::CameraFrame EmulatedCamera::grab() {
  if (!camera_) {
    try {
      renderer_ = std::make_unique<render::LabRenderer>(map_, camera_model_);
      camera_ = std::make_unique<render::SimCamera>(
          *renderer_, [this] { return robot_.truePose(); }, [this] { return robot_.timeS(); },
          lighting_);
    } catch (const std::exception& error) {
      robot::CameraFrame frame;
      frame.error = std::string("cannot render the camera: ") + error.what();
      return frame;
    }
  }
  return camera_->grab();
}

}  // namespace speedy::engine
