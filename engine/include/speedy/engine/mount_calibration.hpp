#pragma once
// The webcam's mount (height, tilt, yaw, roll, lateral offset) from frames of the green rectangle
// taken with the robot standing at a marked distance in front of it, for `speedy calibrate mount`.
//
// Placement. The robot stands on the rectangle's approach line (the yellow strip's line, on the
// side away from the strip), facing along it, its centre (the midpoint between the drive wheels'
// contact points, the robot frame's origin) `distance_mm` before the rectangle's near edge. The
// rectangle's corners are then known in the robot frame, and each frame gives the camera's pose
// in that frame (OpenCV's solvePnP on the four corners).
//
// What the frames determine. The lens's height, tilt and roll do not depend on where the robot
// stands on the floor. Its yaw and lateral offset take the robot's heading and sideways placement
// errors as they are (1 deg of heading is 1 deg of yaw). Its distance ahead of the robot's centre
// trades one to one with the placement along the line: it is not calibrated (it is measured on the
// robot with a ruler, [camera.mount] ahead_of_centre_mm); instead the difference between the
// configured and the found value says how far the robot stood from where `distance_mm` says, and
// a difference beyond `max_placement_error_mm` is refused.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "speedy/engine/camera_calibration.hpp"
#include "speedy/robot/camera_model.hpp"
#include "speedy/robot/robot_status.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::engine {

// The rectangle's corners in the robot frame (mm, z = 0) when the robot stands as above, ordered
// near-left, near-right, far-right, far-left (left: the robot's left, +y).
struct MountTarget {
  std::vector<cv::Point3d> corners_mm;
  robot::Pose2D robot_pose;  // where the robot stands, map frame
};

// Throws CalibrationError when `map` has no green rectangle, or no yellow strip or dock to say
// which side of it the robot approaches from, or when `distance_mm` is not positive.
MountTarget mountTarget(const world::LabMap& map, double distance_mm);

// The rectangle's four corners in one frame, in undistorted (pinhole) pixels of `camera`'s
// intrinsics, ordered as MountTarget's; empty with `why` set when the frame does not show the
// whole rectangle (no green region, one cut by the image border, or an outline without four
// straight edges).
struct RectangleCorners {
  std::vector<cv::Point2d> pixels;
  std::string why;
};
RectangleCorners findRectangleCorners(const cv::Mat& image_bgr, const robot::CameraModel& camera);

// The camera pose in the robot frame that images `target` at `pixels` (undistorted), as a mount:
// every field including ahead_of_centre_mm. `rms_px` receives the fit's reprojection residual.
robot::CameraMount mountFromCorners(const std::vector<cv::Point3d>& target_mm,
                                    const std::vector<cv::Point2d>& pixels,
                                    const robot::CameraIntrinsics& intrinsics, double& rms_px);

struct MountCalibrationOptions {
  double distance_mm = 0.0;
  // Fewer frames than this leave the hand placement's error unaveraged.
  std::size_t min_images = 5;
  // How far (mm, along the approach line) the robot may have stood from where distance_mm says.
  double max_placement_error_mm = 30.0;
  // A frame whose corners do not fit the rectangle's shape better than this (px RMS) is rejected:
  // its outline was not the whole rectangle (a shadow, a foot, a torn corner).
  double max_corner_rms_px = 1.5;
};

struct MountCalibration {
  // The configured mount with height, tilt, yaw, roll and lateral offset replaced by the median
  // over the frames; ahead_of_centre_mm kept.
  robot::CameraMount mount;
  double found_ahead_of_centre_mm = 0.0;  // median over the frames
  double placement_error_mm = 0.0;        // configured minus found ahead_of_centre_mm
  double height_spread_mm = 0.0;          // max - min over the frames
  double tilt_spread_deg = 0.0;
  double yaw_spread_deg = 0.0;
  double corner_rms_px = 0.0;     // each frame's own pose fit, RMS over every corner
  double placement_rms_px = 0.0;  // the calibrated mount at the marked placement, every corner
  std::vector<std::filesystem::path> used;
  std::vector<std::filesystem::path> rejected;
  std::vector<std::string> rejected_why;  // one per rejected image
};

// Finds the rectangle in each image and combines the frames. `camera` supplies the intrinsics and
// distortion (after `calibrate camera`) and the configured mount. Throws CalibrationError when an
// image cannot be read or differs from the camera's size, when fewer than options.min_images show
// the whole rectangle, or when the placement error exceeds options.max_placement_error_mm.
MountCalibration calibrateMount(const std::vector<std::filesystem::path>& images,
                                const robot::CameraParams& camera, const world::LabMap& map,
                                const MountCalibrationOptions& options);

}  // namespace speedy::engine
