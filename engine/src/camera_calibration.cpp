#include "speedy/engine/camera_calibration.hpp"

#include <algorithm>
#include <cctype>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace speedy::engine {
namespace {

bool isImageFile(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* known : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"}) {
    if (extension == known) return true;
  }
  return false;
}

// The board's inner corners in its own plane (z = 0), in mm, row by row as findChessboardCorners
// returns them.
std::vector<cv::Point3f> boardCorners(const ChessboardSpec& board) {
  std::vector<cv::Point3f> corners;
  for (int y = 0; y < board.inner_corners_y; ++y) {
    for (int x = 0; x < board.inner_corners_x; ++x) {
      corners.emplace_back(static_cast<float>(x * board.square_mm),
                           static_cast<float>(y * board.square_mm), 0.0f);
    }
  }
  return corners;
}

std::string namesOf(const std::vector<std::filesystem::path>& paths, std::size_t at_most) {
  std::string text;
  for (std::size_t k = 0; k < paths.size() && k < at_most; ++k) {
    text += (k ? ", " : "") + paths[k].filename().string();
  }
  if (paths.size() > at_most) text += ", ...";
  return text;
}

}  // namespace

ChessboardSpec parseChessboardSpec(const std::string& text, double square_mm,
                                   const std::string& flag) {
  ChessboardSpec board;
  board.square_mm = square_mm;
  const std::size_t x = text.find('x');
  const auto count = [&](const std::string& part) {
    if (part.empty() || part.size() > 3 ||
        !std::all_of(part.begin(), part.end(), [](unsigned char c) { return std::isdigit(c); })) {
      return -1;
    }
    return std::stoi(part);
  };
  if (x != std::string::npos) {
    board.inner_corners_x = count(text.substr(0, x));
    board.inner_corners_y = count(text.substr(x + 1));
  }
  if (x == std::string::npos || board.inner_corners_x < 3 || board.inner_corners_y < 3) {
    throw std::invalid_argument(flag + " '" + text +
                                "': expected COLSxROWS, the board's inner corners, each 3 or more "
                                "(a board of 10x7 squares is 9x6)");
  }
  if (board.inner_corners_x == board.inner_corners_y) {
    // A square grid of corners has no orientation: views would pair corners ambiguously.
    throw std::invalid_argument(flag + " '" + text +
                                "': the two counts must differ so that the board's orientation "
                                "is seen");
  }
  if (!(square_mm > 0.0) || square_mm > 1000.0) {
    throw std::invalid_argument("--square-mm " + std::to_string(square_mm) +
                                ": the printed square's side in mm, 0 < s <= 1000");
  }
  return board;
}

std::string framesWithWhy(const std::vector<std::filesystem::path>& paths,
                          const std::vector<std::string>& why, std::size_t at_most) {
  std::string text;
  for (std::size_t k = 0; k < paths.size() && k < at_most; ++k) {
    text += (k ? "; " : "") + paths[k].filename().string() + ": " + why[k];
  }
  if (paths.size() > at_most) text += "; ...";
  return text;
}

std::vector<std::filesystem::path> calibrationImages(const std::filesystem::path& folder) {
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) {
    throw CalibrationError("--images '" + folder.string() + "': not a folder");
  }
  std::vector<std::filesystem::path> images;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.is_regular_file() && isImageFile(entry.path())) images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end());
  if (images.empty()) {
    throw CalibrationError("--images '" + folder.string() +
                           "': no image files (.png, .jpg, .jpeg, .bmp, .tif, .tiff)");
  }
  return images;
}

CameraCalibration calibrateCamera(const std::vector<std::filesystem::path>& images,
                                  const CameraCalibrationOptions& options) {
  const cv::Size pattern(options.board.inner_corners_x, options.board.inner_corners_y);
  const std::vector<cv::Point3f> board = boardCorners(options.board);
  CameraCalibration result;
  cv::Size image_size;
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const std::filesystem::path& path : images) {
    const cv::Mat gray = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw CalibrationError(path.string() + ": cannot read the image");
    if (image_size.empty()) {
      image_size = gray.size();
    } else if (gray.size() != image_size) {
      throw CalibrationError(path.string() + ": " + std::to_string(gray.cols) + "x" +
                             std::to_string(gray.rows) + " pixels where the first image has " +
                             std::to_string(image_size.width) + "x" +
                             std::to_string(image_size.height) + ": one camera, one size");
    }
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(
        gray, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (!found) {
      result.rejected.push_back(path);
      continue;
    }
    // Sub-pixel refinement in a window smaller than a square's side in the image.
    cv::cornerSubPix(gray, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
    object_points.push_back(board);
    image_points.push_back(corners);
    result.used.push_back(path);
  }
  if (result.used.size() < options.min_images) {
    throw CalibrationError(
        "the whole " + std::to_string(pattern.width) + "x" + std::to_string(pattern.height) +
        " board was found in " + std::to_string(result.used.size()) + " of " +
        std::to_string(images.size()) + " images; at least " + std::to_string(options.min_images) +
        " are needed" +
        (result.rejected.empty() ? "" : " (not found in: " + namesOf(result.rejected, 8) + ")") +
        ". Check --board (inner corners, not squares) and that each image shows the whole board");
  }
  cv::Mat camera_matrix = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat distortion = cv::Mat::zeros(5, 1, CV_64F);
  std::vector<cv::Mat> rotations;
  std::vector<cv::Mat> translations;
  const int flags = options.fit_k3 ? 0 : cv::CALIB_FIX_K3;
  result.rms_reprojection_px =
      cv::calibrateCamera(object_points, image_points, image_size, camera_matrix, distortion,
                          rotations, translations, flags);
  result.width_px = image_size.width;
  result.height_px = image_size.height;
  result.fx_px = camera_matrix.at<double>(0, 0);
  result.fy_px = camera_matrix.at<double>(1, 1);
  result.cx_px = camera_matrix.at<double>(0, 2);
  result.cy_px = camera_matrix.at<double>(1, 2);
  result.k1 = distortion.at<double>(0);
  result.k2 = distortion.at<double>(1);
  result.p1 = distortion.at<double>(2);
  result.p2 = distortion.at<double>(3);
  result.k3 = distortion.at<double>(4);
  return result;
}

void applyCalibration(const CameraCalibration& calibration, robot::CameraParams& camera) {
  robot::CameraParams calibrated = camera;
  calibrated.intrinsics = {calibration.width_px, calibration.height_px, calibration.fx_px,
                           calibration.fy_px,    calibration.cx_px,     calibration.cy_px};
  calibrated.distortion = {calibration.k1, calibration.k2, calibration.p1, calibration.p2,
                           calibration.k3};
  robot::CameraModel checked(calibrated);
  camera = calibrated;
}

}  // namespace speedy::engine
