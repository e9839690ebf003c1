#pragma once
// Speedy's webcam: where it sits on the Pioneer, how it is tilted and what it sees. One place for
// every camera number; the renderer, the ground truth and the tests all read them from here.
//
// Derivation of the defaults (SPEC section 2). Both floor distances are measured on the floor from
// the point straight below the camera's optical centre, along the image's centre column:
//   near edge of the view  d_near = 400 mm  (the report's "about 40 cm"),
//   far edge of the view   d_far  = 1400 mm (the report's "maximum radius about 140 cm").
// With the camera at height h = 400 mm, the bottom image row looks down at atan(h / d_near) = 45.000 deg
// below the horizon and the top row at atan(h / d_far) = 15.945 deg. Hence
//   vertical field of view = 45.000 - 15.945 = 29.055 deg,
//   tilt of the optical axis below the horizon = (45.000 + 15.945) / 2 = 30.473 deg.
// Square pixels on a 320x240 sensor then give a focal length of 120 / tan(14.527 deg) = 463.1 px and a
// horizontal field of view of 2 atan(160 / 463.1) = 38.1 deg, a usual webcam lens. The whole view lies
// below the horizon: nothing higher than the camera is ever seen.
//
// The mount is on the front of the top plate, 220 mm ahead of the robot's centre (the Pioneer 1 is
// 500 mm long), so the near edge of the view is 620 mm and the far edge 1620 mm ahead of the robot's
// centre. The height is an assumption: the report shows the webcam above the front sonar ring.

namespace speedy::render {

struct CameraModel {
  // Mount, in the robot frame (x forward from the robot's centre, y left), millimetres.
  double mount_x_mm = 220.0;
  double mount_y_mm = 0.0;
  double mount_height_mm = 400.0;
  // Angle of the optical axis below the horizontal (fixed on the robot, as in the report).
  double tilt_down_deg = 30.4727;
  double vertical_fov_deg = 29.0546;
  // Image size. The vision conventions assume 320x240; other sizes exist only for experiments and
  // for provoking a context failure in tests.
  int width_px = 320;
  int height_px = 240;
  // Depth range of the render, millimetres from the camera.
  double near_clip_mm = 20.0;
  double far_clip_mm = 30000.0;

  // Focal length in pixels (same for x and y: square pixels, principal point at the image centre).
  double focalLengthPx() const;
  double horizontalFovDeg() const;
  // Floor distance from the point below the camera to where the bottom / top image edge of the centre
  // column meets the floor. farFloorDistanceMm() is +infinity when the top edge looks at or above the
  // horizon.
  double nearFloorDistanceMm() const;
  double farFloorDistanceMm() const;
};

}  // namespace speedy::render
