// The emulated robot's webcam (what `speedy emulate --vision-port` serves) under realism: drawn
// through the true mount and lens, in the drawn scene, with the drawn sensor effects, as a
// simulated trial's webcam is; without realism, the configured camera in the nominal lab.

#include "speedy/engine/emulated_camera.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "speedy/engine/config.hpp"
#include "speedy/engine/realism.hpp"
#include "speedy/render/lab_renderer.hpp"
#include "speedy/render/sim_camera.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::engine {
namespace {

// The green rectangle of lab.map is centred at (2000, 4270): in view.
constexpr robot::Pose2D kFacingGreenFromOneMetre{2000.0, 3270.0, 90.0};
constexpr std::uint64_t kSeed = 7;
constexpr int kGrabs = 4;

double meanAbsoluteDifference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat difference;
  cv::absdiff(a, b, difference);
  const cv::Scalar mean = cv::mean(difference);
  return (mean[0] + mean[1] + mean[2]) / 3.0;
}

TEST(EmulatedCameraTest, UnderRealismItIsTheTrueWebcamInTheDrawnScene) {
  const world::LabMap map = world::loadMap(std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map");
  const Config config;
  EmulatedPioneer robot(map, kFacingGreenFromOneMetre, kSeed);
  RealismPlan plan;
  plan.mode = RealismMode::kRandomized;
  const TrialRealism realism = drawTrialRealism(plan, config.realism, kSeed);
  ASSERT_FALSE(render::isNominal(realism.camera.sensor));
  ASSERT_FALSE(render::isNominal(realism.scene));
  const robot::CameraModel true_camera(render::trueCamera(config.camera, realism.camera));

  EmulatedCamera emulated(map, robot, render::Lighting{}, true_camera, realism.scene,
                          realism.camera.sensor, render::sensorEffectsSeed(kSeed));
  render::LabRenderer renderer(map, true_camera, realism.scene);
  render::SimCamera expected(
      renderer, [&robot](double time_s) { return robot.truePoseAt(time_s); },
      [&robot] { return robot.timeS(); }, render::Lighting{}, realism.camera.sensor,
      render::sensorEffectsSeed(kSeed));
  EmulatedCamera nominal(map, robot, render::Lighting{}, cameraModel(config));

  for (int grab = 0; grab < kGrabs; ++grab) {
    const robot::CameraFrame frame = emulated.grab();
    const robot::CameraFrame want = expected.grab();
    const robot::CameraFrame plain = nominal.grab();
    ASSERT_EQ(frame.ok, want.ok) << "grab " << grab << ": " << frame.error;
    ASSERT_TRUE(plain.ok) << plain.error;
    if (frame.ok) {  // else a frame dropped, as the sensor's stream says
      EXPECT_EQ(meanAbsoluteDifference(frame.image_bgr, want.image_bgr), 0.0) << "grab " << grab;
      EXPECT_GT(meanAbsoluteDifference(frame.image_bgr, plain.image_bgr), 5.0)
          << "grab " << grab << " looks like the nominal lab";
    }
    robot.apply(robot::MotionCommand::heading(150));
    robot.advanceToNextStatus();
  }
}

}  // namespace
}  // namespace speedy::engine
