#pragma once
// The real webcam and recorded runs as a robot::Camera, over OpenCV's VideoCapture:
//   v4l2:/dev/videoN   a V4L2 device, asked for 320x240; a background thread keeps the newest frame,
//                      so grab() never blocks on the device
//   file:PATH          a video file, a folder of images (served in name order) or one image; served
//                      one frame per grab(), looping at the end
// Frames of any other size are resized to 320x240 (and grey or BGRA converted to BGR). A camera that
// stops delivering frames is reported as CameraFrame{ok=false, error=why}, never a crash or a hang;
// the vision treats that as "not seen".

#include <memory>
#include <stdexcept>
#include <string>

#include "speedy/robot/camera.hpp"

namespace speedy::hw {

class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CaptureCameraConfig {
  // A live device whose newest frame is older than this reports ok=false.
  double stale_after_s = 0.5;
};

// Parses `spec` (v4l2:DEVICE or file:PATH) and opens the camera. Throws std::invalid_argument for a
// malformed spec (naming it and the accepted forms) and CameraError when the device or files cannot
// be opened. "sim" is not handled here: the caller picks the rendered camera itself.
std::unique_ptr<robot::Camera> openCamera(const std::string& spec, CaptureCameraConfig config = {});

// Opens a V4L2 device (e.g. "/dev/video0"). Throws CameraError.
std::unique_ptr<robot::Camera> openV4l2Camera(const std::string& device_path,
                                              CaptureCameraConfig config = {});
// Opens a video file, an image folder or a single image. Throws CameraError (missing path, empty
// folder, unreadable video).
std::unique_ptr<robot::Camera> openFileCamera(const std::string& path);

// Resizes to 320x240 and converts to 3-channel BGR; empty stays empty.
cv::Mat toCameraImage(const cv::Mat& frame);

}  // namespace speedy::hw
