#include "speedy/robot/webcam_mount.hpp"

#include <cmath>
#include <numbers>

namespace speedy::robot {

double WebcamMount::focalLengthPx() const {
  return (image_height_px / 2.0) / std::tan(vertical_fov_deg * std::numbers::pi / 360.0);
}

}  // namespace speedy::robot
