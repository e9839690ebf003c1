#include "speedy/render/camera_model.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace speedy::render {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

double CameraModel::focalLengthPx() const {
  return (height_px / 2.0) / std::tan(vertical_fov_deg * kDegToRad / 2.0);
}

double CameraModel::horizontalFovDeg() const {
  return 2.0 * std::atan((width_px / 2.0) / focalLengthPx()) / kDegToRad;
}

double CameraModel::nearFloorDistanceMm() const {
  const double down_deg = tilt_down_deg + vertical_fov_deg / 2.0;
  return mount_height_mm / std::tan(down_deg * kDegToRad);
}

double CameraModel::farFloorDistanceMm() const {
  const double down_deg = tilt_down_deg - vertical_fov_deg / 2.0;
  if (down_deg <= 0.0) {
    return std::numeric_limits<double>::infinity();
  }
  return mount_height_mm / std::tan(down_deg * kDegToRad);
}

}  // namespace speedy::render
