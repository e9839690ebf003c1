#pragma once
// Finds the two floor-tape landmarks in one webcam image and reports them in the original vision
// program's conventions (SPEC section 2):
//   green  = centroid of the visible part of the green rectangle, x 0..320, y 0..240 (pixels);
//   yellow = midpoint of the yellow strip inside the bottom band (the bottom 20 rows), x mapped to
//            -50..50 by round((x_px - 160) * 50 / 160), y the constant kYellowReportedY;
//   999 999 = not seen.
//
// How (the passes over the whole image in integer arithmetic, one each, colour_pass.hpp: bit for
// bit what the OpenCV calls they stand for give, without those calls' thread-pool dispatch and
// repeated passes; OpenCV operations on the masks and blobs; loops over the 300 pixels of the white
// balance's thumbnail, where a call costs more than its work, and over a few lines of a blob):
//   1. The frame is averaged down to 160x120 (the green search works there; the bottom band is kept
//      at full resolution for the yellow midpoint).
//   2. The illuminant is estimated by a grey world over the near-neutral pixels of a 20x15 thumbnail
//      (the floor, not the tape), so a colour-temperature shift or a tinted lamp is undone before
//      any colour test.
//   3. Each pixel is classified by homogeneous linear tests on the white-balanced channels (for
//      green: red and blue both below a fraction of green; a pixel that also passes the yellow
//      tests is strip, not green), derived from the tape colours the map gives and tolerances the
//      configuration sets (colourGates). A test of that form does not change when
//      the whole pixel is scaled, so the classification survives brightness changes; a margin in
//      8-bit levels keeps sensor noise on the grey floor out. The white balance is folded into the
//      coefficients of the tests, evaluated in fixed point as cv::transform would, each saturating
//      at a pass, and combined as a grey conversion and a threshold would (fixedPointTests).
//   4. A 3x3 mean before the green tests and a morphological opening after them remove speckle;
//      contours give candidate blobs. What follows the colour tests runs on the rows or the
//      bounding box that hold colour (openBlobs): the same masks as over the whole frame.
//   5. Size and shape checks reject distractors, most of them on the blob's floor footprint (its
//      outline mapped onto the floor through the camera model, robot::CameraModel): the visible part of
//      the green rectangle must fit in 42 x 18 cm, and a blob that touches no image border (so is
//      not cut by it) must cover a fair share of that; a rectangle stays convex in perspective and
//      when cut by the border; green fragments along the edge of a larger green object belong to
//      it; the yellow strip must cross into the bottom band and be about as wide on the floor as
//      the tape. Anything standing up (a green box) maps onto the floor far larger than it is and
//      fails -- except the lowest few centimetres of a box face at the far edge of the view, cut by
//      the image's top border, whose footprint is no larger than the rectangle's far part. Those
//      are told by their sides: a box's vertical edges, mapped onto the floor, are rays from the
//      point below the lens, so the footprint widens away from the camera, where the sides of a
//      floor rectangle cut by the border are parallel, meet beyond it at a right angle, or meet
//      at its near corner (standsUp). That needs sides long enough to judge: a box seen face on
//      with its foot a dozen rows or more below the border. A box turned towards the camera (its
//      foot a V, its vertical edges a few rows long) or also cut by a side border still passes
//      for the tape, unless its foot is a V whose halves are lit as two faces of a box are
//      (showsTwoFaces: a step in level along the vertical through the V's corner; the tape, flat,
//      has one normal). A blob touching no border that is smaller than the whole rectangle but has
//      the footprint of one of the map's green floor patches whole (a sticker) is that patch.
//   6. Pieces an occluder cut off the rectangle are joined to it when together they still fit.

#include <array>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "speedy/controller/vision/detector.hpp"
#include "speedy/controller/vision_types.hpp"
#include "speedy/robot/camera_model.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::controller::vision {

// The tape hue uncertainty's upper bound: turned further, a green tape's colour could become
// another colour's (a yellow's, a blue's) and no test derived from it would mean "green".
inline constexpr double kMaxTapeHueUncertaintyDeg = 30.0;
// The tape saturation uncertainty's upper bound: a tape scaled further could be grey.
inline constexpr double kMaxTapeSaturationUncertainty = 0.5;

struct DetectorParams {
  // --- What the colour tests expect: the tapes' colours (from the map) and the floor's ---
  // Every colour test is derived from these (colourGates): a detector told another tape colour
  // looks for that colour, and nothing in it was picked from a rendered image.
  // The tapes' colours as the map gives them (SpeedyGreenTape / SpeedyYellowTape Color=;
  // useMapLandmarks), under the light in which the floor has the floor colour below.
  world::RgbColor green_tape_color = world::GreenTape{}.color;
  world::RgbColor yellow_tape_color = world::YellowStrip{}.color;
  // The floor's colour in the same light (the map has none; the default is the simulated lab's
  // grey-beige linoleum, render::scene_style::kFloorColor). The white balance makes the floor grey,
  // so a tape is expected at its colour relative to the floor's.
  world::RgbColor floor_color{126, 122, 114};

  // --- Colour tolerances, on white-balanced channels (all ratios: brightness-invariant) ---
  // A tape pixel keeps at least this share of its expected saturation (green: 1 - max(r, b) / g,
  // yellow: 1 - b / mean(r, g)): the rest may be lost to a lamp's glare, which adds white light,
  // and to blur mixing the tape's edge with the grey floor.
  double min_saturation_share = 0.47;
  // Green: the green level at least this fraction of the frame's mean level (deep-shadow noise).
  double green_min_level_fraction = 0.12;
  // A green blob's hue, (b - r) / (g - r) of its mean white-balanced colour, from the tape's
  // expected hue minus the warm tolerance to it plus the cold one. The hue is unchanged by
  // brightness and by added white light; what the tolerances absorb is the tape's own variation
  // within its colour family, sensor noise, and what the frame-wide white balance leaves of a
  // lamp's tint where the lamp falls on the tape: a warm lamp's pool (red up, blue down) lowers the
  // hue, and a warm lamp is the common case, hence the larger warm side. (On 2,000 randomly lit
  // rendered frames the lab's tape measures 0.18..0.29 around its expected 0.27, a teal tape
  // 0.45..0.54 around 0.52.) The one test that tells a green object of another hue, cut by the
  // image's top border to the tape's floor footprint, from the tape: a lab sets it from its own
  // tape and lamps. Skipped when the blob's green reaches `green_hue_saturation_level` (8-bit): a
  // clipped channel is no measure of hue.
  double green_hue_warm_tolerance = 0.09;
  double green_hue_cold_tolerance = 0.03;
  // How far the real tapes' hue may lie from the colours the detector is told (degrees of HSV
  // hue, at most 30): makers' batches and fading of vinyl tape, and the webcam's own colour
  // rendering, which no map colour knows. Every colour test of both tapes takes the tape's colour
  // turned this far either way (colourGates). 8 deg is the sim-to-real issue's family of one tape
  // colour (docs/realism.md, [realism.scene] tape_hue_shift); after `speedy calibrate tape` the
  // calibration's spread is enough. A green object of the tape's family (the lab's green box) then
  // passes the colour tests, and only its floor footprint tells it from the tape.
  double tape_hue_uncertainty_deg = 8.0;
  // How far the real tape's saturation may lie from the map colour's, as a share of it, either
  // way: fading vinyl pales, makers' batches differ (the sim-to-real issue's family,
  // docs/realism.md, [realism.scene] tape_saturation_scale 0.8..1.1). The hue window takes every
  // colour of the family (colourGates): on a floor that is not grey, the white balance moves a
  // paler tape's hue (trial 97 of `batch --trials 1000 --seed 1 --realism randomized`: a tape
  // turned 7.9 deg towards blue at 0.84 of the map's saturation measured 0.42..0.45, beyond a
  // window that took the map's saturation only). At most kMaxTapeSaturationUncertainty.
  double tape_saturation_uncertainty = 0.2;
  int green_hue_saturation_level = 250;
  // Yellow: green / red at least the tape's own ratio times (1 - yellow_orange_tolerance), and
  // red / green at least the tape's times (1 - yellow_green_tolerance): the tape's hue within its
  // family and a white-balance residual move it along the red-green axis, towards orange by a warm
  // residual, towards yellow-green by a cold one.
  double yellow_orange_tolerance = 0.22;
  double yellow_green_tolerance = 0.46;
  // Every colour test must be passed by this many 8-bit levels (sensor noise on the grey floor).
  double colour_margin_levels = 4.0;

  // --- White balance ---
  // Gains are clamped to [1/max, max]: enough to undo a colour-temperature shift, not enough to
  // "balance" a frame filled by one coloured object to grey.
  double max_white_balance_gain = 1.45;

  // --- Floor geometry and the landmarks' real sizes (from the map: useMapLandmarks) ---
  // The camera the frames come from: where each pixel looks at the floor (Speedy's webcam unless
  // told otherwise; give another camera its own).
  robot::CameraModel camera;
  // How well that camera's mount is known. A footprint is too large only if it is too large seen
  // through a camera tilted down by this much more and mounted this much lower (the pose that
  // shows the floor smallest), too small only if too small through the opposite one. A webcam
  // clamped on the top plate by hand and measured with a protractor and a rule is known to about
  // the sim-to-real issue's +-3 deg and +-15 mm ([realism.camera] mount_tilt, mount_height); after
  // `speedy calibrate mount`, use its residual.
  double mount_tilt_uncertainty_deg = 3.0;
  double mount_height_uncertainty_mm = 15.0;
  // Without a map: the lab's tape, SPEC section 1.
  double green_length_mm = 420.0;  // across the approach line
  double green_depth_mm = 180.0;
  double yellow_width_mm = world::YellowStrip{}.width_mm;
  // A green blob's floor footprint may exceed the rectangle by this much (pixel quantisation at
  // 1.4 m, blur, the half-resolution mask): its width at most depth + margin, its diameter at most
  // the diagonal + margin, its area at most (length + margin) x (depth + margin).
  double footprint_margin_mm = 30.0;
  // ... plus this many full-resolution pixels' worth of floor at the blob's far edge: far away a
  // pixel spans about 2 cm of floor, and blur and the half-resolution mask add about a pixel.
  double footprint_margin_px = 1.0;
  // The yellow strip's footprint above the band at most the tape's width plus this (quantisation
  // and blur; a mat or a box is wider), and at least this share of the tape's width unless it runs
  // into green (a thin line along the image's lower edge is an edge of something else; the strip's
  // stub under the rectangle is not).
  double yellow_width_margin_mm = 15.0;
  double yellow_min_width_share = 0.24;

  // --- Green size and shape ---
  // Smallest blob (full-resolution pixels) taken for a piece of the landmark, and its smallest
  // floor area as a share of the rectangle's (a sliver at the image border).
  int green_min_area_px = 48;
  double green_min_floor_share = 0.025;
  // A blob touching no image border is the whole landmark or a partly hidden one: its floor area
  // must be at least this share of the rectangle's.
  double green_min_isolated_floor_share = 0.25;
  // The map's flat distractors (floor patches: a doormat, a sticker; useMapLandmarks fills it,
  // empty without a map). A blob touching no image border that is smaller on the floor than the
  // whole rectangle, so could only be a partly hidden one, but has the footprint of one of these
  // whole, in a colour the green tests accept, is taken for that patch: the map holds a patch of
  // that footprint (where it lies is not used), and nothing says the tape is hidden.
  std::vector<world::Distractor> floor_patches;
  // Area / convex-hull area; a floor rectangle stays convex in perspective and under clipping.
  double green_min_solidity = 0.8;
  // How far (full-resolution pixels) the green mask's outline may lie from the object's true edge:
  // a pixel of blur and the half-resolution mask's own pixel (two full-resolution ones). Used where
  // a blob's edge directions are judged (the standing-face test, LandmarkDetector::standsUp): an
  // edge's direction on the floor is known only to within this at each of its ends.
  double green_edge_uncertainty_px = 2.0;
  // The shortest side (full-resolution pixels in the image) whose direction the standing-face test
  // judges at all. Over a shorter side what bends the outline besides the edge uncertainty above
  // outweighs a standing face's spread: blur rounds the corner below over about one edge
  // uncertainty, a bump of the outline there makes a corner of its own, a torn tape corner cuts
  // the side off at a slant, and the lens's barrel distortion, which the camera model may not
  // know, bends straight edges near the image's top corners. Not derived from those: at 8 px, tape
  // cut by the top border in randomized frames (lens k1 down to -0.3, torn corners up to 70 mm)
  // was taken for standing faces, and 12 px keeps a margin over that; a lab with a calibrated
  // lens and unworn tape may lower it. Shorter sides leave the blob to the other tests: a box's
  // foot that close to the border still passes for the tape.
  double green_min_judged_side_px = 12.0;
  // The least difference in level between two faces of a box meeting at a vertical edge, as a share
  // of their mean level, that the two-faces test (LandmarkDetector::showsTwoFaces) takes for two
  // faces: a blob cut by the image's top border whose V-shaped foot shows such a step along the
  // vertical through its lowest corner is the corner of something standing up (the lab's green
  // box), not the near corner of the floor rectangle. Below it, what marks a flat tape's level
  // along such a line -- the edge of a furniture or lamp shadow, scuffs of worn tape -- is too
  // alike. Not derived: on randomly lit randomized frames (dataset seeds 11 and 12) steps on the
  // tape measured up to 0.024 and the box's corners 0.064 to 0.108; a box whose faces the lamp
  // lights alike keeps passing for the tape. 1 turns the test off.
  double green_face_min_step_share = 0.04;

  // --- Yellow in the bottom band (full-resolution pixels) ---
  int yellow_min_width_px = 4;
  // The strip must cross at least this fraction of the band's rows.
  double yellow_min_band_rows_fraction = 0.3;
  int yellow_min_area_px = 120;
  // The strip's shape is judged on the bottom `yellow_context_rows` rows (about 16 cm of floor):
  // there its floor footprint must be no wider than the tape (a yellow mat or box is).
  int yellow_context_rows = 80;
};

// The colour tests DetectorParams' colours and tolerances make, on white-balanced channels.
struct ColourGates {
  // Green pixels: red and blue each at most this fraction of green.
  double green_max_other_to_green = 0.0;
  // Green blobs: the hue (b - r) / (g - r) of the mean colour within [min, max].
  double green_min_hue = 0.0;
  double green_max_hue = 0.0;
  // Yellow pixels: blue at most this fraction of mean(red, green); green at least this fraction
  // of red (not orange), red at least this fraction of green (not yellow-green).
  double yellow_max_blue_to_red_green = 0.0;
  double yellow_min_green_to_red = 0.0;
  double yellow_min_red_to_green = 0.0;
  // The tapes' expected white-balanced colours as (b, g, r), their levels relative to the
  // floor's mean level, and the green tape's expected hue.
  cv::Vec3d green_expected_bgr;
  cv::Vec3d yellow_expected_bgr;
  double green_expected_hue = 0.0;
};
// Throws std::invalid_argument naming the colour when a tape's colour cannot be told from the
// floor by these tests: a "green" tape whose green is not above its red and blue, a "yellow" one
// whose blue is not below its red and green, or a floor level of 0.
ColourGates colourGates(const DetectorParams& params);

// `params` with the map's tape colours and landmark sizes (SpeedyGreenTape, SpeedyYellowTape); a
// map without one of the tapes leaves that tape's defaults.
DetectorParams useMapLandmarks(DetectorParams params, const world::LabMap& map);

// `raw` (CV_8UC1, 0 or 255) opened by the 3x3 square into `opened` (made raw's size), and the
// outer contours (cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE) of the result: the same mask and
// contours as cv::morphologyEx and cv::findContours over the whole image, worked out on the
// bounding box of raw's non-zero pixels only (the detector's masks are mostly empty).
void openBlobs(const cv::Mat& raw, cv::Mat& opened, std::vector<std::vector<cv::Point>>& contours);
// The same, given the bounding box of raw's non-zero pixels (as cv::boundingRect(raw) gives it).
void openBlobs(const cv::Mat& raw, const cv::Rect& nonzero_box, cv::Mat& opened,
               std::vector<std::vector<cv::Point>>& contours);

// Why a blob was or was not taken, for tools and tests (LandmarkDetector::lastBlobs()).
struct BlobReport {
  Landmark landmark = Landmark::kGreen;
  cv::Rect box_px;  // full-resolution image pixels
  int area_px = 0;
  double floor_long_mm = 0.0;   // its floor footprint's diameter
  double floor_short_mm = 0.0;  // and width (smallest extent over all directions)
  double floor_area_mm2 = 0.0;
  const char* verdict = "";  // "landmark", "piece", or the first check it failed
  double hue = -1.0;         // green: the hue tested (ColourGates), -1 when not tested
};

struct LandmarkDetection {
  Observation green;
  Observation yellow;
};

// Not thread-safe: a detector reuses its buffers between frames; give each thread its own.
class LandmarkDetector : public Detector {
 public:
  // Throws std::invalid_argument as colourGates does.
  explicit LandmarkDetector(DetectorParams params = {});

  // image_bgr: 320x240 CV_8UC3 in BGR order; anything else throws std::invalid_argument naming the
  // size and type received. Both observations carry `taken_at_s`. Takes about 0.1 ms on one core
  // (`speedy bench vision`), in the calling thread only.
  LandmarkDetection detect(const cv::Mat& image_bgr, double taken_at_s = 0.0) override;

  const DetectorParams& params() const { return params_; }
  const ColourGates& gates() const { return gates_; }
  // The colour masks of the last detect() after the opening, for tools and tests: green at 160x120,
  // yellow for the bottom band at 320x20.
  const cv::Mat& lastGreenMask() const { return green_mask_; }
  const cv::Mat& lastYellowBandMask() const { return yellow_mask_; }
  // The white-balance gains (B, G, R) applied to the last frame.
  cv::Vec3d lastWhiteBalanceGains() const { return gains_bgr_; }
  // Every blob of the last frame big enough to be considered, with its verdict.
  const std::vector<BlobReport>& lastBlobs() const { return blobs_; }

 private:
  struct Footprint {
    double long_mm = 0.0, short_mm = 0.0, area_mm2 = 0.0;
  };
  void estimateWhiteBalance();
  Observation findGreen(double taken_at_s);
  Observation findYellow(const cv::Mat& image_bgr, double taken_at_s);
  // The yellow pixel tests (ColourGates) on (b, g, r, 1) with the white balance folded in.
  cv::Matx34d yellowTests() const;
  // The floor footprint of a contour given in pixels of an image scaled by 1/`scale` from full
  // resolution, its top-left at full-resolution row `row_offset`.
  // Seen through `camera`: one of params_.camera, smallest_camera_, largest_camera_.
  Footprint footprint(const std::vector<cv::Point>& contour, double scale, int row_offset,
                      const robot::CameraModel& camera);
  // True when a green blob cut by the image's top border only (its contour at half resolution)
  // cannot be part of a floor rectangle because its two sides, mapped onto the floor through the
  // camera that shows the floor steepest within the mount uncertainty, spread apart away from the
  // camera at an angle between 0 and 90 deg, even with each side's ends moved by
  // green_edge_uncertainty_px: the footprint of a vertical face. Through a camera tilted down at
  // least as far as the real one, a floor rectangle's parallel sides never spread away from it.
  bool standsUp(const std::vector<cv::Point>& contour);
  // True when a green blob cut by the image's top border (its contour at half resolution) comes
  // down to a V whose two halves are two faces of a box, not one floor surface: across the line
  // from the V's lowest corner towards the vertical vanishing point (the camera model's image of a
  // vertical there) the level steps by at least green_face_min_step_share of it, by five standard
  // errors, flat on either side and the same along the line's lower and upper half. Two faces at
  // right angles are lit differently by any lamp not square to both; the tape, flat on the floor,
  // has one normal throughout.
  bool showsTwoFaces(const std::vector<cv::Point>& contour) const;
  // The first of green_like_patches_ whose whole footprint the blob's (its contour at half
  // resolution) matches within `slack_mm` in diameter, width and area, through the configured
  // camera or one at either end of the mount uncertainty; none when no patch matches.
  const world::Distractor* wholePatchLike(const std::vector<cv::Point>& contour, double slack_mm);
  // True when the green mask shows green right above `full_box` (full-resolution pixels): a strip
  // stub ending at the rectangle's near edge.
  bool touchesGreenAbove(const cv::Rect& full_box) const;
  // The hue (ColourGates::green_min_hue) of the blob in blob_scratch_ within `half_box`
  // (half-resolution pixels); none when its green saturates.
  std::optional<double> greenHue(const cv::Rect& half_box);

  DetectorParams params_;
  // The frame detect() is working on (showsTwoFaces reads its full-resolution levels).
  const cv::Mat* frame_bgr_ = nullptr;
  ColourGates gates_;
  // params_.floor_patches whose colour passes the green tests (the others never make a blob).
  std::vector<world::Distractor> green_like_patches_;
  // params_.camera with its mount moved within the mount's uncertainty so that the floor looks
  // smallest (steeper, lower) and largest (flatter, higher).
  robot::CameraModel smallest_camera_;
  robot::CameraModel largest_camera_;
  cv::Vec3d gains_bgr_{1.0, 1.0, 1.0};
  double mean_level_ = 0.0;
  // Buffers reused across frames.
  // The frame at half resolution and the bottom band at full resolution, as planes (B, G, R).
  std::array<cv::Mat, 3> half_planes_, band_planes_;
  cv::Mat green_raw_mask_, green_mask_, blob_scratch_;
  cv::Mat yellow_raw_mask_, yellow_mask_;
  cv::Mat context_raw_mask_, context_mask_;
  std::vector<BlobReport> blobs_;
  std::vector<cv::Point2f> floor_points_, floor_hull_;
};

}  // namespace speedy::controller::vision
