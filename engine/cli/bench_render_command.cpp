// `speedy bench render`: frames per second of the simulated webcam at 320x240 on one core, for
// typical views of the lab, against the floor of what any frame costs (a bare clear and read-back
// of an empty frame, measured in the same run).
//
// With randomized scene realism (render::sampleSceneRealism, the factors --scene-factors names):
// one renderer per sampled scene, as a trial would have, each held for a run of frames under the
// random lightings; the scene is built before the clock starts (a trial builds it once).
//
// With randomized realism as a trial of `--realism randomized` sees it (camera_realism_fps): each
// sampled scene also with a sampled webcam (render::sampleCameraRealism, every factor: its mount
// and lens through render::trueCamera, its sensor effects through a render::SimCamera) while the
// robot turns at kTurnDegPerS, so that motion blur and the rolling shutter act.
//
// Rates are per second of the rendering thread's CPU time (llvmpipe renders on the calling thread,
// LP_NUM_THREADS=0), so they mean "on one core" even on a loaded machine; the wall-clock rate of
// the main measurement is printed beside it.

#include <time.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "speedy/engine/config.hpp"
#include "speedy/render/camera_realism.hpp"
#include "speedy/render/dataset_poses.hpp"
#include "speedy/render/lab_renderer.hpp"
#include "speedy/render/scene_realism.hpp"
#include "speedy/render/sim_camera.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::cli {
namespace {

struct BenchRenderOptions {
  std::string map_path;
  int frames = 3000;
  bool json = false;
  std::string config_path;
  std::string scene_factors = "all";
};

// "all", "none" or a comma-separated list of factor names (render::kSceneRealismFactorNames).
render::SceneRealismFactors parseSceneFactors(std::string_view text) {
  if (text == "all") return render::kAllSceneRealismFactors;
  if (text == "none") return render::kNoSceneRealismFactors;
  render::SceneRealismFactors factors = render::kNoSceneRealismFactors;
  std::string known;
  for (const render::SceneRealismFactorName& entry : render::kSceneRealismFactorNames) {
    known += known.empty() ? "" : ", ";
    known += entry.name;
  }
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    const std::string_view name = text.substr(0, comma);
    bool found = false;
    for (const render::SceneRealismFactorName& entry : render::kSceneRealismFactorNames) {
      if (entry.name == name) {
        factors |= render::factorBit(entry.factor);
        found = true;
      }
    }
    if (!found) {
      throw std::invalid_argument(
          fmt::format("--scene-factors: unknown factor '{}' (expected all, none or a list of: {})",
                      name, known));
    }
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
  }
  return factors;
}

// Typical views: a fixed mixture of the dataset poses (near, far and beside the green rectangle,
// along the strip into the station, facing distractors, anywhere), plus the docked pose.
constexpr int kPoseCount = 48;
constexpr std::uint64_t kPoseSeed = 20240;
constexpr int kWarmUpFrames = 50;
// Sampled scenes for the realism measurement, each held for this many frames in turn.
constexpr int kRealismScenes = 4;
constexpr int kFramesPerScene = 250;
// The webcam's frame rate in a trial, and the robot's turn while the sampled webcams grab.
constexpr double kFramesPerSecond = 10.0;
constexpr double kTurnDegPerS = 40.0;

double threadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + now.tv_nsec * 1e-9;
}

struct Rate {
  double cpu_fps = 0.0;
  double wall_fps = 0.0;
};

template <typename Frame>
Rate framesPerSecond(int frames, Frame&& frame) {
  for (int i = 0; i < kWarmUpFrames; ++i) {
    frame(i);
  }
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = threadCpuSeconds();
  for (int i = 0; i < frames; ++i) {
    frame(i);
  }
  const double cpu_s = threadCpuSeconds() - cpu_start;
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return {cpu_s > 0.0 ? frames / cpu_s : 0.0, wall_s > 0.0 ? frames / wall_s : 0.0};
}

int runBenchRender(const BenchRenderOptions& options) {
  if (options.frames < 1) {
    throw std::invalid_argument("--frames must be at least 1");
  }
  const render::SceneRealismFactors scene_factors = parseSceneFactors(options.scene_factors);
  const engine::Config config = engine::loadConfigOrDefaults(options.config_path);
  const world::LabMap map = world::loadMap(options.map_path);
  render::LabRenderer renderer(map, engine::cameraModel(config));
  std::vector<robot::Pose2D> poses;
  for (int i = 0; i < kPoseCount; ++i) {
    poses.push_back(render::sampleDatasetPose(map, renderer.camera(), kPoseSeed, i).pose);
  }
  if (map.dock) {
    poses.push_back(map.dock->docked_pose);
  }
  std::vector<render::Lighting> random_lightings;
  for (int i = 0; i < 16; ++i) {
    random_lightings.push_back(render::randomLighting(kPoseSeed, i, config.lighting));
  }
  const render::Lighting nominal;
  render::RenderOutput output;
  const auto pose_of = [&poses](int frame) {
    return poses[static_cast<std::size_t>(frame) % poses.size()];
  };

  const Rate bare =
      framesPerSecond(options.frames, [&](int) { renderer.clearAndReadBack(output.image_bgr); });
  const Rate scene = framesPerSecond(options.frames, [&](int frame) {
    renderer.renderInto(pose_of(frame), nominal, frame, false, output);
  });
  const double truth_fps = framesPerSecond(options.frames, [&](int frame) {
                             renderer.renderInto(pose_of(frame), nominal, frame, true, output);
                           }).cpu_fps;
  // Lighting changes rarely in a trial (once per trial): each random lighting is held for a run of
  // frames, as it would be.
  const double effects_fps = framesPerSecond(options.frames, [&](int frame) {
                               const render::Lighting& lighting =
                                   random_lightings[(frame / 200) % random_lightings.size()];
                               renderer.renderInto(pose_of(frame), lighting, frame, false, output);
                             }).cpu_fps;
  std::vector<render::LabRenderer> realism_renderers;
  for (int i = 0; i < kRealismScenes; ++i) {
    realism_renderers.emplace_back(
        map, engine::cameraModel(config),
        render::sampleSceneRealism(render::SceneRealismRanges{}, kPoseSeed + i, scene_factors));
  }
  const auto realistic_of = [&realism_renderers](int frame) -> render::LabRenderer& {
    return realism_renderers[(frame / kFramesPerScene) % realism_renderers.size()];
  };
  const double realism_plain_fps =
      framesPerSecond(options.frames, [&](int frame) {
        realistic_of(frame).renderInto(pose_of(frame), nominal, frame, false, output);
      }).cpu_fps;
  const double realism_fps =
      framesPerSecond(options.frames, [&](int frame) {
        const render::Lighting& lighting =
            random_lightings[(frame / 200) % random_lightings.size()];
        realistic_of(frame).renderInto(pose_of(frame), lighting, frame, false, output);
      }).cpu_fps;
  // The sampled webcams, each on a renderer of its true camera and its scene, under the random
  // lightings; the robot stands at each view and turns.
  std::vector<render::LabRenderer> camera_renderers;
  std::vector<render::SimCamera> cameras;
  int camera_frame = 0;
  const auto turning_pose_at = [&](double time_s) {
    robot::Pose2D pose = pose_of(camera_frame);
    pose.heading_deg += kTurnDegPerS * (time_s - camera_frame / kFramesPerSecond);
    return pose;
  };
  const auto clock_s = [&camera_frame] { return camera_frame / kFramesPerSecond; };
  camera_renderers.reserve(kRealismScenes);
  for (int i = 0; i < kRealismScenes; ++i) {
    const render::CameraRealism drawn = render::sampleCameraRealism(
        config.realism.camera, kPoseSeed + i, render::kAllCameraRealismFactors);
    camera_renderers.emplace_back(
        map, robot::CameraModel(render::trueCamera(config.camera, drawn)),
        render::sampleSceneRealism(config.realism.scene, kPoseSeed + i, scene_factors));
    cameras.emplace_back(camera_renderers.back(), turning_pose_at, clock_s,
                         random_lightings[static_cast<std::size_t>(i)], drawn.sensor,
                         render::sensorEffectsSeed(kPoseSeed + i));
  }
  const double camera_realism_fps =
      framesPerSecond(options.frames, [&](int frame) {
        camera_frame = frame;
        render::SimCamera& camera = cameras[(frame / kFramesPerScene) % cameras.size()];
        camera.setLighting(random_lightings[(frame / 200) % random_lightings.size()]);
        camera.grab();
      }).cpu_fps;
  const double fps = scene.cpu_fps;
  const double bare_fps = bare.cpu_fps;
  const auto of_bare = [bare_fps](double rate) { return bare_fps > 0.0 ? rate / bare_fps : 0.0; };
  const double ratio = of_bare(fps);

  if (options.json) {
    std::cout << nlohmann::json{{"fps", fps},
                                {"bare_fps", bare_fps},
                                {"ratio", ratio},
                                {"wall_fps", scene.wall_fps},
                                {"truth_fps", truth_fps},
                                {"effects_fps", effects_fps},
                                {"effects_ratio", of_bare(effects_fps)},
                                {"realism_plain_fps", realism_plain_fps},
                                {"realism_fps", realism_fps},
                                {"realism_ratio", of_bare(realism_fps)},
                                {"camera_realism_fps", camera_realism_fps},
                                {"camera_realism_ratio", of_bare(camera_realism_fps)},
                                {"scene_factors", options.scene_factors},
                                {"frames", options.frames},
                                {"poses", poses.size()},
                                {"width_px", renderer.camera().intrinsics().width_px},
                                {"height_px", renderer.camera().intrinsics().height_px},
                                {"map", options.map_path},
                                {"config_hash", engine::configHash(config)}}
                     .dump()
              << std::endl;
  } else {
    std::cout << fmt::format("bench render: {}x{} on one core, {} frames over {} lab views of {}\n",
                             renderer.camera().intrinsics().width_px,
                             renderer.camera().intrinsics().height_px, options.frames, poses.size(),
                             options.map_path);
    std::cout << fmt::format(
        "  {:.0f} frames/s (target >= 3000); bare clear + read-back {:.0f} "
        "frames/s; ratio {:.2f}\n",
        fps, bare_fps, ratio);
    std::cout << fmt::format(
        "  (per CPU second of the rendering thread; by the wall clock {:.0f} "
        "frames/s)\n",
        scene.wall_fps);
    std::cout << fmt::format(
        "  with ground truth {:.0f} frames/s; random lighting and effects "
        "{:.0f} frames/s ({:.2f} of bare)\n",
        truth_fps, effects_fps, of_bare(effects_fps));
    std::cout << fmt::format(
        "  randomized scene realism ({}): {:.0f} frames/s under nominal light, {:.0f} with random "
        "lighting and effects ({:.2f} of bare)\n",
        options.scene_factors, realism_plain_fps, realism_fps, of_bare(realism_fps));
    std::cout << fmt::format(
        "  and a randomized webcam (mount, lens, sensor effects; turning at {:.0f} deg/s): {:.0f} "
        "frames/s ({:.2f} of bare)\n",
        kTurnDegPerS, camera_realism_fps, of_bare(camera_realism_fps));
  }
  return 0;
}

const CommandRegistration kRegistration{
    "bench", [](CLI::App& parent, int& exit_code) {
      auto* command = parent.add_subcommand(
          "render", "Simulated webcam speed: frames/s at 320x240 on one core vs a bare read-back");
      auto options = std::make_shared<BenchRenderOptions>();
      options->map_path = defaultMapPath().string();
      command->add_option("--map", options->map_path, "Lab map (ARIA .map)")->capture_default_str();
      command->add_option("--frames", options->frames, "Frames per measurement")
          ->capture_default_str();
      command->add_flag("--json", options->json, "Print one JSON object");
      command
          ->add_option("--scene-factors", options->scene_factors,
                       "Scene realism factors of the realism measurement: all, none, or a "
                       "comma-separated list (floor_texture, floor_gloss, tape_color, ...)")
          ->capture_default_str();
      addConfigOption(command, options->config_path);
      command->callback([options, &exit_code] { exit_code = runBenchRender(*options); });
    }};

}  // namespace
}  // namespace speedy::cli
