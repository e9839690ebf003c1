#pragma once
// Speedy's webcam as mounted on the Pioneer: the one set of numbers that the renderer
// (render::CameraModel) and the vision's floor geometry (controller/vision FloorView and the
// synthetic test scenes) start from. The derivation from the report is in render/camera_model.hpp.

#include "speedy/robot/camera.hpp"

namespace speedy::robot {

struct WebcamMount {
  double ahead_of_centre_mm = 220.0;  // the lens, ahead of the robot's centre
  double height_mm = 320.0;           // above the floor
  double tilt_down_deg = 33.1715;     // of the optical axis below the horizontal
  double vertical_fov_deg = 39.9171;
  int image_width_px = kImageWidthPx;
  int image_height_px = kImageHeightPx;

  // Focal length in pixels (square pixels, principal point at the image centre).
  double focalLengthPx() const;
};

inline constexpr WebcamMount kSpeedyWebcam{};

}  // namespace speedy::robot
