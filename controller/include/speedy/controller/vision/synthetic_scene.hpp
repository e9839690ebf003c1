#pragma once
// Synthetic webcam frames with exact ground truth, for the detector's tests and the vision benchmark
// where no rendered set is at hand: a mottled grey floor seen through a pinhole camera tilted down at
// it (the view spans 40..140 cm from the lens, SPEC section 2), the green rectangle and the yellow strip
// drawn as floor polygons in perspective, coloured distractor shapes and grey occluders drawn in the
// image, then lighting effects. The truth comes from the drawn tape masks, not from colour tests.
//
// This is a stand-in for the OSMesa renderer, not a model of it: same camera geometry and lighting
// ranges, but flat colours, no walls and no 3D objects.

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "speedy/controller/vision_types.hpp"
#include "speedy/robot/camera_model.hpp"

namespace speedy::controller::vision {

// A rectangle lying on the floor: centre, length along `yaw_deg` (0 = pointing straight ahead,
// positive to the left) and width across it. Floor points are (forward_cm, left_cm) in the robot's
// axes from the point on the floor under the camera's lens.
struct FloorRect {
  double centre_forward_cm = 90.0;
  double centre_left_cm = 0.0;
  double yaw_deg = 0.0;
  double length_cm = 18.0;
  double width_cm = 42.0;
};

// A filled shape drawn in the image (distractor or occluder).
struct ImageShape {
  enum class Kind { kDisc, kRectangle, kTriangle };
  Kind kind = Kind::kDisc;
  cv::Point2d centre_px{160.0, 120.0};
  cv::Size2d size_px{10.0, 10.0};  // disc: size.width is the diameter
  double angle_deg = 0.0;
  cv::Scalar colour_bgr{128, 128, 128};
};

struct SyntheticLighting {
  double brightness = 1.0;            // global factor (0.4 .. 1.6 in the robustness tests)
  cv::Vec3d tint_bgr{1.0, 1.0, 1.0};  // colour temperature: warm light has B < 1 < R
  // The renderer's colour-temperature gains for shift t in -1 (cold) .. +1 (warm).
  static cv::Vec3d temperatureTint(double shift) {
    return {1.0 - 0.30 * shift, 1.0 + 0.03 * shift, 1.0 + 0.25 * shift};
  }
  double noise_sigma = 0.0;   // Gaussian sensor noise, 8-bit levels
  double shadow_depth = 0.0;  // 0..1: darkening of a soft shadow across part of the view
  int blur_kernel_px = 0;     // odd Gaussian kernel size; 0 = no blur
};

// Nominal tape colours of the rendered lab, BGR.
inline const cv::Scalar kSyntheticGreenBgr{60, 160, 30};
inline const cv::Scalar kSyntheticYellowBgr{30, 200, 230};

struct SyntheticScene {
  std::optional<FloorRect> green;             // the green rectangle (42 x 18 cm by default)
  std::optional<FloorRect> yellow;            // the yellow strip (5 cm wide)
  std::vector<ImageShape> distractors;        // drawn over the tape
  std::vector<ImageShape> occluders;          // drawn last: they hide tape and distractors
  cv::Scalar green_bgr = kSyntheticGreenBgr;  // the tapes' colours
  cv::Scalar yellow_bgr = kSyntheticYellowBgr;
  SyntheticLighting lighting;
  std::uint64_t seed = 1;  // floor texture, noise and shadow placement
};

struct SyntheticFrame {
  cv::Mat image_bgr;  // 320x240 CV_8UC3
  // Truth in the vision conventions (SPEC section 2); taken_at_s 0. Yellow y is
  // vision::kYellowReportedY when seen.
  Observation green_truth;
  Observation yellow_truth;
  double green_visible_fraction = 0.0;  // visible pixels / pixels of the whole projected rectangle
};

// Seen through `camera` (robot::CameraModel: Speedy's webcam by default, the renderer's camera).
SyntheticFrame renderSyntheticScene(const SyntheticScene& scene,
                                    const robot::CameraModel& camera = {});

// A yellow strip of the lab's shape: from the green rectangle's centre towards the robot.
FloorRect yellowStripTowardsRobot(const FloorRect& green, double length_cm = 138.0,
                                  double width_cm = 5.0);

// A varied scene (landmarks near, far, partial or absent, distractors, random lighting within the
// ranges the detector must survive), item `index` of the stream `seed`. For benchmarks and broad
// tests.
SyntheticScene randomSyntheticScene(std::uint64_t seed, std::uint64_t index);

}  // namespace speedy::controller::vision
