#include "speedy/render/sim_camera.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <numbers>
#include <stdexcept>
#include <utility>

#include <opencv2/core.hpp>

#include "image_effects.hpp"
#include "speedy/robot/random_stream.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::render {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Below this image motion (px) over the frame the turn is not applied at all.
constexpr double kNegligibleTurnPx = 1e-3;
// The blur's samples: at most this far apart (px) while there are at most kMaxBlurSamples. Each
// costs a remap of the frame.
constexpr double kMaxBlurSampleSpacingPx = 2.0;
constexpr int kMaxBlurSamples = 16;
// Auto-exposure changes the exposure itself (before the sensor clips, as a webcam does), so it
// renders at brightness x gain, within what render::validate(Lighting) accepts.
constexpr double kMinExposureGain = 1.0 / 8.0;
constexpr double kMaxExposureGain = 8.0;
// The first frame is metered at most this many times, until the gain changes by less than this
// share.
constexpr int kFirstFrameMeterings = 6;
constexpr double kSettledExposureChange = 0.01;
constexpr double kMinWhiteBalanceGain = 0.5;
constexpr double kMaxWhiteBalanceGain = 2.0;

// The share of the way to the target a first-order lag of `time_constant_frames` moves per frame.
double lagStep(double time_constant_frames) {
  return time_constant_frames <= 0.0 ? 1.0 : 1.0 - std::exp(-1.0 / time_constant_frames);
}

thread_local CameraTimes camera_times;

double threadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + static_cast<double>(now.tv_nsec) * 1e-9;
}

}  // namespace

CameraTimes cameraTimesOnThisThread() { return camera_times; }

std::uint64_t sensorEffectsSeed(std::uint64_t run_seed) {
  return robot::deriveSeed(run_seed, "sim-camera-sensor");
}

SimCamera::SimCamera(LabRenderer& renderer, std::function<robot::Pose2D()> true_pose,
                     std::function<double()> clock_s, const Lighting& lighting)
    : SimCamera(renderer,
                true_pose ? std::function<robot::Pose2D(double)>(
                                [pose = std::move(true_pose)](double) { return pose(); })
                          : nullptr,
                std::move(clock_s), lighting, SensorEffects{}, 0) {}

SimCamera::SimCamera(LabRenderer& renderer, std::function<robot::Pose2D(double)> true_pose_at_s,
                     std::function<double()> clock_s, const Lighting& lighting,
                     const SensorEffects& effects, std::uint64_t seed)
    : renderer_(renderer),
      true_pose_at_s_(std::move(true_pose_at_s)),
      clock_s_(std::move(clock_s)),
      drop_random_(robot::makeRandomStream(seed, "camera-drops")) {
  if (!true_pose_at_s_ || !clock_s_) {
    throw std::invalid_argument("SimCamera needs both a true-pose and a clock function");
  }
  setLighting(lighting);
  validate(effects);
  effects_ = effects;
  if (effects_.exposure_time_s > 0.0 || effects_.readout_time_s > 0.0) {
    turn_warp_ = std::make_unique<TurnWarp>(renderer_.camera());
  }
}

SimCamera::~SimCamera() = default;
SimCamera::SimCamera(SimCamera&&) noexcept = default;

void SimCamera::setLighting(const Lighting& lighting) {
  validate(lighting);
  lighting_ = lighting;
}

robot::CameraFrame SimCamera::grab() {
  robot::CameraFrame frame;
  const std::uint64_t frame_index = frame_counter_++;
  const double now_s = clock_s_();
  if (effects_.dropped_frame_probability > 0.0 || effects_.repeated_frame_probability > 0.0) {
    const double draw = std::uniform_real_distribution<double>(0.0, 1.0)(drop_random_);
    if (draw < effects_.dropped_frame_probability) {
      frame.ok = false;
      frame.error = "sim-camera: frame dropped (simulated)";
      return frame;
    }
    if (has_previous_ &&
        draw < effects_.dropped_frame_probability + effects_.repeated_frame_probability) {
      robot::CameraFrame repeated = previous_;
      repeated.image_bgr = previous_.image_bgr.clone();
      return repeated;
    }
  }
  frame.captured_at_s = now_s - effects_.latency_s;
  try {
    const double render_start_s = threadCpuSeconds();
    const robot::Pose2D pose = true_pose_at_s_(frame.captured_at_s);
    frame.image_bgr = renderer_.render(pose, exposedLighting(), frame_index, false).image_bgr;
    // The camera settles on its first frame: it meters and exposes it again until the exposure
    // holds (clipped light makes a frame meter darker than it is, so once is not enough).
    for (int metering = 0;
         effects_.auto_exposure && !gains_settled_ && metering < kFirstFrameMeterings; ++metering) {
      const double wanted = wantedExposureGain(cv::mean(frame.image_bgr));
      if (std::abs(wanted - exposure_gain_) <= kSettledExposureChange * exposure_gain_) break;
      exposure_gain_ = wanted;
      frame.image_bgr = renderer_.render(pose, exposedLighting(), frame_index, false).image_bgr;
    }
    const double effects_start_s = threadCpuSeconds();
    camera_times.render_s += effects_start_s - render_start_s;
    applyEffects(frame.image_bgr, frame.captured_at_s);
    camera_times.effects_s += threadCpuSeconds() - effects_start_s;
    frame.ok = true;
  } catch (const std::exception& error) {
    frame.ok = false;
    frame.error = std::string("sim-camera: ") + error.what();
  }
  if (frame.ok && effects_.repeated_frame_probability > 0.0) {
    previous_ = frame;
    previous_.image_bgr = frame.image_bgr.clone();
    has_previous_ = true;
  }
  return frame;
}

void SimCamera::applyEffects(cv::Mat& image, double capture_s) {
  if (turn_warp_) applyTurn(image, capture_s);
  if (effects_.auto_exposure || effects_.auto_white_balance) applyGains(image);
  if (effects_.yuyv) applyYuyvChroma(image);
  if (effects_.mjpeg_quality > 0) applyJpeg(image, effects_.mjpeg_quality, jpeg_buffer_);
}

void SimCamera::applyTurn(cv::Mat& image, double capture_s) {
  const int rows = image.rows;
  const double reference_deg = true_pose_at_s_(capture_s).heading_deg;
  const auto turnAt = [&](double time_s) {
    return robot::wrapDeg(true_pose_at_s_(time_s).heading_deg - reference_deg) * kDegToRad;
  };
  // The time row `row` ends its exposure.
  const auto rowEnd = [&](int row) {
    return capture_s -
           effects_.readout_time_s * static_cast<double>(rows - 1 - row) / std::max(1, rows - 1);
  };
  // How far the image moves over each row's exposure, and over the whole frame.
  double blur_px = 0.0;
  double turn_px = 0.0;
  std::vector<double> start_rad(static_cast<std::size_t>(rows));
  std::vector<double> end_rad(static_cast<std::size_t>(rows));
  for (int row = 0; row < rows; ++row) {
    const double end_s = rowEnd(row);
    end_rad[row] = turnAt(end_s);
    start_rad[row] =
        effects_.exposure_time_s > 0.0 ? turnAt(end_s - effects_.exposure_time_s) : end_rad[row];
    blur_px =
        std::max(blur_px, std::abs(end_rad[row] - start_rad[row]) * turn_warp_->pixelsPerRad());
    turn_px = std::max({turn_px, std::abs(end_rad[row]) * turn_warp_->pixelsPerRad(),
                        std::abs(start_rad[row]) * turn_warp_->pixelsPerRad()});
  }
  if (turn_px < kNegligibleTurnPx) return;
  const int samples =
      effects_.exposure_time_s > 0.0
          ? std::clamp(static_cast<int>(std::ceil(blur_px / kMaxBlurSampleSpacingPx)) + 1, 2,
                       kMaxBlurSamples)
          : 1;
  turn_rad_.resize(static_cast<std::size_t>(samples * rows));
  for (int sample = 0; sample < samples; ++sample) {
    for (int row = 0; row < rows; ++row) {
      double turn = end_rad[row];
      if (samples > 1) {
        const double fraction = static_cast<double>(sample) / (samples - 1);
        if (sample == 0) {
          turn = start_rad[row];
        } else if (sample < samples - 1) {
          turn = turnAt(rowEnd(row) - effects_.exposure_time_s * (1.0 - fraction));
        }
      }
      turn_rad_[static_cast<std::size_t>(sample * rows + row)] = turn;
    }
  }
  turn_warp_->apply(image, turn_rad_, samples);
}

Lighting SimCamera::exposedLighting() const {
  Lighting exposed = lighting_;
  exposed.brightness =
      std::clamp(lighting_.brightness * exposure_gain_, kMinBrightness, kMaxBrightness);
  return exposed;
}

double SimCamera::wantedExposureGain(const cv::Scalar& means) const {
  const double level = std::max(1.0, (means[0] + means[1] + means[2]) / 3.0);
  // The gain that brings this frame, exposed at exposure_gain_, to the target level, within what
  // the sensor can do and what the renderer can show.
  const double achievable_min = kMinBrightness / lighting_.brightness;
  const double achievable_max = kMaxBrightness / lighting_.brightness;
  return std::clamp(exposure_gain_ * effects_.exposure_target_level / level,
                    std::max(kMinExposureGain, achievable_min),
                    std::min(kMaxExposureGain, achievable_max));
}

void SimCamera::applyGains(cv::Mat& image) {
  const cv::Scalar means = cv::mean(image);
  const double wanted_gain = wantedExposureGain(means);
  const double green = std::max(1.0, means[1]);
  const auto wantedBalance = [green](double channel_mean) {
    return std::clamp(green / std::max(1.0, channel_mean), kMinWhiteBalanceGain,
                      kMaxWhiteBalanceGain);
  };
  const std::array<double, 3> wanted_balance = {wantedBalance(means[0]), 1.0,
                                                wantedBalance(means[2])};
  if (!gains_settled_) {
    if (effects_.auto_white_balance) white_balance_bgr_ = wanted_balance;
    gains_settled_ = true;
  }
  if (effects_.auto_white_balance) {
    applyChannelGains(image, {white_balance_bgr_[0], white_balance_bgr_[1], white_balance_bgr_[2]});
  }
  if (effects_.auto_exposure) {
    exposure_gain_ +=
        lagStep(effects_.exposure_time_constant_frames) * (wanted_gain - exposure_gain_);
  }
  if (effects_.auto_white_balance) {
    const double step = lagStep(effects_.white_balance_time_constant_frames);
    for (std::size_t channel = 0; channel < 3; ++channel) {
      white_balance_bgr_[channel] += step * (wanted_balance[channel] - white_balance_bgr_[channel]);
    }
  }
}

}  // namespace speedy::render
