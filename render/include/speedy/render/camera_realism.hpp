#pragma once
// Realism factors of the webcam (issue 13, section 1, "Camera mount" and "Lens and sensor"): how
// the camera the robot really carries departs from the one the detector believes in, and what the
// webcam's sensor and driver do to the image. CameraRealism holds one trial's values; its defaults
// switch every factor off. CameraRealismRanges holds what a randomized trial draws from (the
// [realism.camera] section of the configuration file); sampleCameraRealism() draws one trial's
// values, for any subset of the factors.
//
// Two parts with two consumers:
// - Mount and lens: trueCamera() turns the believed camera (the configuration's [camera], which the
//   detector keeps) into the one the renderer draws with.
// - Sensor (SensorEffects): what SimCamera does to each rendered frame, in this order (see
//   sim_camera.hpp for the models): motion blur and rolling shutter from the robot's own turn,
//   auto-exposure and auto-white-balance gains that follow the scene over a few frames, the
//   YUYV 4:2:2 chroma subsampling, MJPEG compression; and, per grab, the frame's latency and
//   dropped or repeated frames.

#include <array>
#include <cstdint>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "speedy/robot/camera_model.hpp"

namespace speedy::render {

// SimCamera's sensor and driver effects; the defaults switch each one off, and a SimCamera with
// SensorEffects{} gives bit for bit the frames of one without.
struct SensorEffects {
  // Auto-exposure: the exposure (before the sensor clips) follows what brings the frame's mean
  // level to target_level, through a first-order lag of time_constant frames (the camera settles
  // on the first frame).
  bool auto_exposure = false;
  double exposure_target_level = 118.0;  // 8-bit mean level the controller aims at
  double exposure_time_constant_frames = 4.0;
  // Auto-white-balance: grey-world gains on blue and red (green's mean over theirs), each limited
  // to 0.5..2, following through a first-order lag of time_constant frames.
  bool auto_white_balance = false;
  double white_balance_time_constant_frames = 8.0;
  // YUYV 4:2:2: each pair of columns shares one chroma sample (the mean of the two).
  bool yuyv = false;
  // MJPEG: the frame goes through JPEG at this quality (1..100); 0: no compression.
  int mjpeg_quality = 0;
  // Motion blur: each row integrates the scene over this exposure, ending at its readout; 0: none.
  double exposure_time_s = 0.0;
  // Rolling shutter: the rows are read out top to bottom over this time, the last row at the
  // frame's stamp; 0: a global shutter.
  double readout_time_s = 0.0;
  // The frame the detector gets shows the scene this long before the clock reads at grab().
  double latency_s = 0.0;
  // Per grab: with dropped_frame_probability no frame (ok = false); else with
  // repeated_frame_probability the previous frame again (its image and stamp).
  double dropped_frame_probability = 0.0;
  double repeated_frame_probability = 0.0;

  bool operator==(const SensorEffects&) const = default;
};

// Every effect off: what SensorEffects{} switches.
bool isNominal(const SensorEffects& effects);
// Throws std::invalid_argument naming the field on a value SimCamera cannot use.
void validate(const SensorEffects& effects);

struct CameraRealism {
  // The true mount minus the believed one.
  double tilt_error_deg = 0.0;  // positive: the camera looks further down
  double height_error_mm = 0.0;
  double yaw_error_deg = 0.0;  // positive: the camera looks further left
  double roll_error_deg = 0.0;
  double lateral_error_mm = 0.0;  // positive: the lens sits further left
  // The lens: radial distortion added to the believed lens's (which is none unless calibrated),
  // and the true focal lengths' (fx and fy alike) relative error.
  double distortion_k1 = 0.0;
  double distortion_k2 = 0.0;
  double focal_length_error = 0.0;  // true / believed - 1

  SensorEffects sensor;

  bool operator==(const CameraRealism&) const = default;
};

// Every factor off.
bool isNominal(const CameraRealism& realism);
// True when the draw moves the camera or changes its lens (not only its sensor): its frames need a
// renderer of their own, drawing through trueCamera().
bool changesGeometry(const CameraRealism& realism);

// The camera the renderer draws with: `believed` with the realism's mount errors added, its k1 and
// k2 increased by the realism's, fx and fy scaled by (1 + focal_length_error) (the principal point
// kept). Throws std::invalid_argument (CameraModel's message) when the result is no camera.
robot::CameraParams trueCamera(const robot::CameraParams& believed, const CameraRealism& realism);

// What a randomized trial draws from: each value uniformly within its range.
struct CameraRealismRanges {
  // Issue 13 (a webcam clamped on the top plate by hand): +-3 deg, +-15 mm, +-2 deg, +-1.5 deg,
  // +-10 mm.
  double tilt_error_max_deg = 3.0;
  double height_error_max_mm = 15.0;
  double yaw_error_max_deg = 2.0;
  double roll_error_max_deg = 1.5;
  double lateral_error_max_mm = 10.0;
  // Issue 13: k1 -0.3..0 (barrel, as a fixed-focus wide webcam lens); k2 "small": assumed
  // 0..0.1 (barrel lenses calibrate with a k2 of a few hundredths, of the other sign than k1; with
  // k1 = -0.3 and the focal length 5 % short a negative k2 would fold the image's corners over).
  double distortion_k1_min = -0.3;
  double distortion_k1_max = 0.0;
  double distortion_k2_min = 0.0;
  double distortion_k2_max = 0.1;
  // Issue 13: +-5 %.
  double focal_length_error_max = 0.05;
  // Assumed: webcams aim at about mid-grey (18 % reflectance is 118 in sRGB); 100..140.
  double exposure_target_level_min = 100.0;
  double exposure_target_level_max = 140.0;
  // Issue 13 ("adapt over several frames"); assumed 2..6 frames.
  double exposure_time_constant_min_frames = 2.0;
  double exposure_time_constant_max_frames = 6.0;
  // Assumed: white balance adapts more slowly than exposure, 4..12 frames.
  double white_balance_time_constant_min_frames = 4.0;
  double white_balance_time_constant_max_frames = 12.0;
  // Assumed: UVC webcams' MJPEG modes compress at quality 50..90.
  int mjpeg_quality_min = 50;
  int mjpeg_quality_max = 90;
  // Assumed: indoors a 30 fps webcam's auto-exposure runs long, 8..33 ms (at most a frame period).
  double exposure_time_min_s = 0.008;
  double exposure_time_max_s = 0.033;
  // Assumed: a CMOS webcam reads its rows out over most of a 30 fps frame period, 15..30 ms.
  double readout_time_min_s = 0.015;
  double readout_time_max_s = 0.030;
  // Issue 13: 30..150 ms from exposure to the application (USB webcams, UVC driver).
  double latency_min_s = 0.03;
  double latency_max_s = 0.15;
  // Assumed: a busy USB bus loses or repeats a few frames in a hundred.
  double dropped_frame_probability_min = 0.0;
  double dropped_frame_probability_max = 0.05;
  double repeated_frame_probability_min = 0.0;
  double repeated_frame_probability_max = 0.05;
};

// The factors, each switchable on its own (bits of a CameraRealismFactors mask).
enum class CameraRealismFactor : std::uint32_t {
  kMountTilt = 1u << 0,
  kMountHeight = 1u << 1,
  kMountYaw = 1u << 2,
  kMountRoll = 1u << 3,
  kMountLateral = 1u << 4,
  kLensDistortion = 1u << 5,
  kFocalLength = 1u << 6,
  kAutoExposure = 1u << 7,
  kAutoWhiteBalance = 1u << 8,
  kYuyv = 1u << 9,
  kMjpeg = 1u << 10,
  kMotionBlur = 1u << 11,
  kRollingShutter = 1u << 12,
  kLatency = 1u << 13,
  kDroppedFrames = 1u << 14,  // drops and repeats
};
using CameraRealismFactors = std::uint32_t;
inline constexpr CameraRealismFactors kNoCameraRealismFactors = 0;
inline constexpr CameraRealismFactors kAllCameraRealismFactors = 0x7fffu;

constexpr CameraRealismFactors factorBit(CameraRealismFactor factor) {
  return static_cast<CameraRealismFactors>(factor);
}

// Every factor with its name ("mount_tilt", ...), in bit order: for --realism options and the
// per-factor ablation table.
struct CameraRealismFactorName {
  CameraRealismFactor factor;
  std::string_view name;
};
extern const std::array<CameraRealismFactorName, 15> kCameraRealismFactorNames;

// Throws std::invalid_argument naming the field when a range is reversed or out of what the
// camera accepts.
void validate(const CameraRealismRanges& ranges);

// One trial's values of the factors in `factors`, drawn from `ranges`; the others off. Each factor
// draws from its own stream (robot::makeRandomStream(seed, "camera-realism", bit index)), so a
// factor's value does not depend on which others are on, and the same seed gives the same draw.
CameraRealism sampleCameraRealism(const CameraRealismRanges& ranges, std::uint64_t seed,
                                  CameraRealismFactors factors = kAllCameraRealismFactors);

// {"tilt_error_deg":0.0,...,"auto_exposure":false,...}: every field by its name above, flat (the
// sensor's fields beside the mount's), for trial records and labels.jsonl.
nlohmann::json toJson(const CameraRealism& realism);
// The inverse of toJson. Throws std::invalid_argument naming the key on a missing or unknown key,
// a value of the wrong type, or sensor values validate() refuses.
CameraRealism cameraRealismFromJson(const nlohmann::json& json);

}  // namespace speedy::render
