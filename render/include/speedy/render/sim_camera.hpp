#pragma once
// The simulator's webcam: robot::Camera over a LabRenderer. A trial cannot tell it from the real
// camera: each grab() renders the view from the robot's true pose and stamps it with the
// simulation clock.
//
// With SensorEffects (camera_realism.hpp) it also behaves like the webcam's sensor and driver.
// Each grab():
// 1. Dropped / repeated frame: with dropped_frame_probability the grab gives ok = false and no
//    image; else with repeated_frame_probability it gives the previous frame again (image and
//    stamp; a first frame is always new). One uniform draw per grab from the stream
//    robot::makeRandomStream(seed, "camera-drops"), only when either probability is positive.
// 2. Latency: the capture time is the clock minus latency_s; the frame shows the true pose at that
//    time and is stamped with it (captured_at_s), as a UVC driver stamps a frame at its end.
// 3. Rolling shutter and motion blur (TurnWarp, image_effects.hpp): the image is rendered at the
//    capture time's pose, which is the last row's at the end of its exposure. Row v (of H) ends its
//    exposure (H - 1 - v) / (H - 1) * readout_time_s earlier and integrates the scene over the
//    exposure_time_s before that; the robot's turn over those times (from the pose source) warps
//    each row, and the blur is the mean of samples over the exposure, at most 2 px apart while
//    there are at most 16 (each sample costs a remap of the frame). Only the turn acts (not the
//    drive forward), and nothing is done when the turn moves the image by less than 0.001 px.
// 4. Auto-exposure and auto-white-balance from the camera's state, which then moves towards what
//    this frame asks for (first-order lags in frames; the first frame is metered, then exposed).
//    Exposure acts before the sensor clips, as a webcam's does: the frame is rendered at the
//    lighting's brightness times the exposure gain (within the renderer's 0.3..2), so a bright
//    lamp is exposed down rather than clipped then greyed. The frame's mean level m (all
//    channels), exposed at gain e, asks for e x exposure_target_level / m, limited to 1/8..8; its
//    channel means ask for blue and red gains of mean_green / mean_channel (grey world), limited
//    to 0.5..2, applied to the frame.
// 5. YUYV chroma subsampling, then MJPEG compression.
// What each effect costs per frame: docs/realism.md.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "speedy/render/camera_realism.hpp"
#include "speedy/render/lab_renderer.hpp"
#include "speedy/render/lighting.hpp"
#include "speedy/robot/camera.hpp"

namespace speedy::render {

class TurnWarp;

// The `seed` argument of SimCamera's constructor for the run (trial, emulator session) of `seed`.
std::uint64_t sensorEffectsSeed(std::uint64_t run_seed);

// What the SimCameras of the calling thread have spent in grab() since the thread started, in the
// thread's CPU time: rendering (the renderer's calls, a first frame's meterings included) and the sensor
// effects applied after it (steps 3-5). For benchmarks (`speedy bench trial`'s per-cycle parts).
struct CameraTimes {
  double render_s = 0.0;
  double effects_s = 0.0;
};
CameraTimes cameraTimesOnThisThread();

class SimCamera : public robot::Camera {
 public:
  // `renderer` must outlive the camera and belong to the thread that calls grab(). `true_pose`
  // gives the robot's true pose in the map frame, `clock_s` the simulation time (the
  // RobotStatus::time_s clock); both are called once per grab(). Throws std::invalid_argument when
  // a function is empty or `lighting` does not validate(). No sensor effects.
  SimCamera(LabRenderer& renderer, std::function<robot::Pose2D()> true_pose,
            std::function<double()> clock_s, const Lighting& lighting = {});

  // With sensor effects. `true_pose_at_s` gives the robot's true pose (map frame) at a time on the
  // clock_s clock, no later than clock_s() (world::SimWorld::truePoseAt); it is called once per
  // grab for the frame's pose, and for each row and blur sample when the readout or exposure time
  // is positive. `seed` seeds the dropped-frame stream. Throws std::invalid_argument when a
  // function is empty, `lighting` or `effects` does not validate().
  SimCamera(LabRenderer& renderer, std::function<robot::Pose2D(double time_s)> true_pose_at_s,
            std::function<double()> clock_s, const Lighting& lighting, const SensorEffects& effects,
            std::uint64_t seed);
  ~SimCamera() override;
  SimCamera(SimCamera&&) noexcept;
  SimCamera& operator=(SimCamera&&) = delete;
  SimCamera(const SimCamera&) = delete;
  SimCamera& operator=(const SimCamera&) = delete;

  // Renders the current view. The frame counter (which seeds the sensor noise) advances on every
  // call. A rendering failure gives ok = false and the reason, never an exception.
  robot::CameraFrame grab() override;
  std::string name() const override { return "sim-camera"; }

  // Changes the lighting from the next frame on (validated as in the constructor).
  void setLighting(const Lighting& lighting);
  const Lighting& lighting() const { return lighting_; }
  const SensorEffects& effects() const { return effects_; }
  std::uint64_t framesGrabbed() const { return frame_counter_; }
  // The auto-exposure gain and the white-balance gains (blue, green, red) the next frame gets.
  double exposureGain() const { return exposure_gain_; }
  const std::array<double, 3>& whiteBalanceGains() const { return white_balance_bgr_; }

 private:
  // Steps 3-5 of the file comment on a freshly rendered image.
  void applyEffects(cv::Mat& image, double capture_s);
  void applyTurn(cv::Mat& image, double capture_s);
  void applyGains(cv::Mat& image);
  // The lighting rendered under the current exposure gain, and the gain a frame of these channel
  // means (cv::mean) calls for.
  Lighting exposedLighting() const;
  double wantedExposureGain(const cv::Scalar& means) const;

  LabRenderer& renderer_;
  std::function<robot::Pose2D(double)> true_pose_at_s_;
  std::function<double()> clock_s_;
  Lighting lighting_;
  SensorEffects effects_;
  std::uint64_t frame_counter_ = 0;

  std::mt19937_64 drop_random_;
  robot::CameraFrame previous_;
  bool has_previous_ = false;
  std::unique_ptr<TurnWarp> turn_warp_;  // only when the readout or exposure time is positive
  std::vector<double> turn_rad_;
  bool gains_settled_ = false;
  double exposure_gain_ = 1.0;
  std::array<double, 3> white_balance_bgr_ = {1.0, 1.0, 1.0};
  // Scratch space of the MJPEG effect, kept from frame to frame.
  std::vector<std::uint8_t> jpeg_buffer_;
};

}  // namespace speedy::render
