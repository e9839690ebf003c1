#pragma once
// The webcam's intrinsics and lens distortion from photographs of a printed chessboard (OpenCV's
// calibrateCamera on the board's inner corners), for `speedy calibrate camera`.

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "speedy/robot/camera_model.hpp"

namespace speedy::engine {

// A chessboard as OpenCV counts it: inner corners (where four squares meet) across and down, and
// the printed side of one square.
struct ChessboardSpec {
  int inner_corners_x = 9;
  int inner_corners_y = 6;
  double square_mm = 25.0;
};

// "9x6" -> 9 by 6 inner corners; throws std::invalid_argument naming `flag` and the text.
ChessboardSpec parseChessboardSpec(const std::string& text, double square_mm,
                                   const std::string& flag);

struct CalibrationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What calibration found. The lens model is OpenCV's (k1, k2, p1, p2, k3), as robot::LensDistortion
// takes it; the principal point is in OpenCV's convention (a pixel's centre at integer coordinates).
struct CameraCalibration {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;
  double k3 = 0.0;
  double rms_reprojection_px = 0.0;             // over every corner of every image used
  std::vector<std::filesystem::path> used;      // images in which the whole board was found
  std::vector<std::filesystem::path> rejected;  // images read but without the whole board
};

struct CameraCalibrationOptions {
  ChessboardSpec board;
  // Fewer views than this leave the focal length and the distortion poorly determined (each view
  // constrains the camera through one homography); OpenCV's own tutorial asks for at least 10.
  std::size_t min_images = 10;
  // k3 is left at zero unless asked for: a webcam's low-distortion lens gives it no support, and
  // fitted anyway it trades off against k1 and k2 outside the board's area.
  bool fit_k3 = false;
};

// The image files (.png, .jpg, .jpeg, .bmp, .tif, .tiff) of `folder`, sorted by name; throws
// CalibrationError naming the folder when it does not exist or holds none.
std::vector<std::filesystem::path> calibrationImages(const std::filesystem::path& folder);

// "name: why; name: why; ..." for the first `at_most` of `paths` (file names only), "; ..." after
// them when there are more: the frames a calibration left out, for its messages.
std::string framesWithWhy(const std::vector<std::filesystem::path>& paths,
                          const std::vector<std::string>& why, std::size_t at_most);

// Finds the board in each image (sub-pixel corners) and calibrates. Throws CalibrationError when an
// image cannot be read, when the images differ in size, or when fewer than options.min_images show
// the whole board (naming how many did and which did not).
CameraCalibration calibrateCamera(const std::vector<std::filesystem::path>& images,
                                  const CameraCalibrationOptions& options);

// The calibrated intrinsics and distortion into `camera` (the mount is left as it is). Throws
// std::invalid_argument (robot::CameraModel's message) when they make no camera.
void applyCalibration(const CameraCalibration& calibration, robot::CameraParams& camera);

}  // namespace speedy::engine
