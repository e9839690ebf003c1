#pragma once
// Off-screen rendering of a lab as Speedy's webcam sees it: OSMesa (Mesa's llvmpipe on the CPU), no
// window, no X server, no GPU. The scene (tape, walls, boxes, docking station, distractors) is
// uploaded once into a vertex buffer when the renderer is made; each frame clears to the floor's
// colour, draws the objects whose bounding circles meet the view in one call, multiplies the lamp's
// pool and the shadow patches onto the floor as a decal, reads the frame back (the projection flips
// it so that no copy is needed to put the image's top row first), then applies blur and sensor
// noise. See lab_renderer.cpp for why each step is done that way. Scene realism
// (scene_realism.hpp), when on, is built into the scene (tape changes, floor marks, furniture
// shadows in the decal) or drawn as two small decals per frame (the robot's shadow, the gloss).
//
// Threads: make one LabRenderer per thread and use it only from that thread. It owns one OSMesa
// context, made current by each call (cheap when it already is). Before the first context of the
// process is created the constructor calls setenv("LP_NUM_THREADS", "0", 0), so llvmpipe rasterises
// on the calling thread instead of starting helper threads (the right choice for many renderers in
// parallel trials; a value already in the environment is kept).
//
// Determinism: the same map, camera, pose, lighting and frame index give a bit-identical image.

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>

#include <opencv2/core/mat.hpp>

#include "speedy/render/ground_truth.hpp"
#include "speedy/render/lighting.hpp"
#include "speedy/render/scene_realism.hpp"
#include "speedy/robot/camera_model.hpp"
#include "speedy/robot/robot_status.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::render {

// Rendering is impossible: OSMesa could not create or bind a context, or a shader failed to build.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RenderOutput {
  cv::Mat image_bgr;                 // CV_8UC3, height_px x width_px, BGR, row 0 = image top
  std::optional<GroundTruth> truth;  // only when asked for
};

class LabRenderer {
 public:
  // Builds the scene of `map` and an OSMesa context of the camera's image size. The view is the
  // camera model's: its mount (offset, height, tilt, yaw, roll) and intrinsics; a distorting lens
  // is rendered as a wider pinhole frame resampled through the lens (a precomputed cv::remap),
  // the ground truth's object ids with it. Throws RenderError when OSMesa cannot make a context
  // of that size. `realism` alters the scene for the renderer's whole life (scene_realism.hpp);
  // the default, every factor off, renders exactly the map. Throws std::invalid_argument when
  // `realism` does not validate().
  explicit LabRenderer(const world::LabMap& map, const robot::CameraModel& camera = {},
                       const SceneRealism& realism = {});
  ~LabRenderer();
  LabRenderer(LabRenderer&&) noexcept;
  LabRenderer& operator=(LabRenderer&&) noexcept;
  LabRenderer(const LabRenderer&) = delete;
  LabRenderer& operator=(const LabRenderer&) = delete;

  // Re-use this renderer (its OpenGL context and compiled shaders, the costly part of making one)
  // for another camera, or another scene realism of the same map: it then renders bit for bit as
  // a new LabRenderer(map(), camera(), sceneRealism()) would. Either does nothing when given the
  // camera (field for field) or the scene it already has. setScene throws
  // std::invalid_argument when `realism` does not validate(); setCamera throws RenderError when
  // OSMesa cannot make a frame of the camera's image size.
  void setCamera(const robot::CameraModel& camera);
  void setScene(const SceneRealism& realism);

  // The view from the camera on a robot at `robot_pose` (the robot's true pose, map frame).
  // `frame_index` seeds the per-frame sensor noise. `want_truth` adds the ground truth (a second,
  // object-id pass: about as costly as the image). Throws std::invalid_argument when `lighting`
  // does not validate().
  RenderOutput render(const robot::Pose2D& robot_pose, const Lighting& lighting,
                      std::uint64_t frame_index, bool want_truth);

  // As render(), into `output`, reusing its image buffer when it has the right size and type: the
  // allocation-free path for loops. A caller that keeps an earlier image must clone() it.
  void renderInto(const robot::Pose2D& robot_pose, const Lighting& lighting,
                  std::uint64_t frame_index, bool want_truth, RenderOutput& output);

  // Clears the frame and reads it back, drawing nothing: the floor of what a frame costs, for
  // `speedy bench render`.
  void clearAndReadBack(cv::Mat& image_bgr);

  const robot::CameraModel& camera() const;
  const world::LabMap& map() const;
  const SceneRealism& sceneRealism() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace speedy::render
