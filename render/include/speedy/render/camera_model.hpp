#pragma once
// Speedy's webcam as rendered: where it sits on the Pioneer, how it is tilted and what it sees. The
// mount's numbers live in robot/webcam_mount.hpp (the vision's floor geometry reads them too); their
// derivation is here.
//
// Derivation of the defaults (SPEC section 2). The report's figure 12 gives two distances from the
// webcam, "about 40 cm" to the near edge of the view and a "maximum radius of about 140 cm"; we
// read both as straight-line distances from the lens to the floor, along the image's centre column.
// With the lens at height h = 320 mm that puts the view on the floor from
//   d_near = sqrt(400^2 - 320^2) = 240 mm  to  d_far = sqrt(1400^2 - 320^2) = 1362.9 mm
// ahead of the point below the lens. (Read as floor distances from the lens instead, the near edge
// would lie 620 mm ahead of the robot's centre: a robot resting on the end stops would no longer
// see the strip, which runs only 300 mm past the contacts, and the original's KeepYellow, which
// checks the stall only while the strip is in view, could never have docked. It did.) The bottom
// image row then looks down at atan(h / d_near) = 53.130 deg below the horizon and the top row at
// atan(h / d_far) = 13.213 deg. Hence
//   vertical field of view = 53.130 - 13.213 = 39.917 deg,
//   tilt of the optical axis below the horizon = (53.130 + 13.213) / 2 = 33.172 deg.
// Square pixels on a 320x240 sensor give a focal length of 120 / tan(19.959 deg) = 330.4 px and a
// horizontal field of view of 2 atan(160 / 330.4) = 51.7 deg, a usual webcam lens. The whole view
// lies below the horizon: nothing higher than the camera is ever seen.
//
// The mount is on the front of the top plate, 220 mm ahead of the robot's centre (the Pioneer 1 is
// 500 mm long), so the view on the floor runs from 460 mm to 1583 mm ahead of the robot's centre;
// at the end stops of the default lab the bottom band looks at the strip 200..240 mm past the
// contacts. The height is an assumption: the report shows the webcam above the front sonar ring.

#include "speedy/robot/webcam_mount.hpp"

namespace speedy::render {

// Defaults: robot::kSpeedyWebcam, the mount the vision's floor geometry uses too.
struct CameraModel {
  // Mount, in the robot frame (x forward from the robot's centre, y left), millimetres.
  double mount_x_mm = robot::kSpeedyWebcam.ahead_of_centre_mm;
  double mount_y_mm = 0.0;
  double mount_height_mm = robot::kSpeedyWebcam.height_mm;
  // Angle of the optical axis below the horizontal (fixed on the robot, as in the report).
  double tilt_down_deg = robot::kSpeedyWebcam.tilt_down_deg;
  double vertical_fov_deg = robot::kSpeedyWebcam.vertical_fov_deg;
  // Image size. The vision conventions assume 320x240; other sizes exist only for experiments and
  // for provoking a context failure in tests.
  int width_px = robot::kSpeedyWebcam.image_width_px;
  int height_px = robot::kSpeedyWebcam.image_height_px;
  // Depth range of the render, millimetres from the camera.
  double near_clip_mm = 20.0;
  double far_clip_mm = 30000.0;

  // Focal length in pixels (same for x and y: square pixels, principal point at the image centre).
  double focalLengthPx() const;
  double horizontalFovDeg() const;
  // Floor distance from the point below the camera to where the bottom / top image edge of the
  // centre column meets the floor. farFloorDistanceMm() is +infinity when the top edge looks at or
  // above the horizon.
  double nearFloorDistanceMm() const;
  double farFloorDistanceMm() const;
};

}  // namespace speedy::render
