// Mount calibration on frames rendered with a hidden camera: a mount perturbed from the configured
// one, a tape of another green than the map's default, and the robot placed by hand (a few mm and a
// degree off the marked spot). The calibration must give the hidden mount back and refuse clearly
// what it cannot calibrate from.

#include "speedy/engine/mount_calibration.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "speedy/engine/config.hpp"
#include "speedy/render/lab_renderer.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::engine {
namespace {

constexpr double kDistanceMm = 700.0;

// What `calibrate camera` found: Speedy's webcam with a webcam-like barrel lens. The mount is the
// configured (nominal) one.
robot::CameraParams configuredCamera() {
  robot::CameraParams camera;
  camera.distortion.k1 = -0.12;
  camera.distortion.k2 = 0.03;
  return camera;
}

// The camera the frames are rendered with: the same lens, the mount off the configured one.
robot::CameraParams hiddenCamera() {
  robot::CameraParams camera = configuredCamera();
  camera.mount.tilt_down_deg += 2.3;
  camera.mount.height_mm -= 11.0;
  camera.mount.yaw_deg += 1.2;
  camera.mount.roll_deg += 0.7;
  camera.mount.lateral_mm += 6.0;
  camera.mount.ahead_of_centre_mm += 4.0;
  return camera;
}

// maps/lab.map with its green tape a teal green (a colour the renderer's default lab never shows).
std::string tealLabText() {
  std::string text = world::readMapText(std::filesystem::path(SPEEDY_SOURCE_DIR) / "maps/lab.map");
  std::size_t replaced = 0;
  for (std::size_t at = text.find("0x1ea03c"); at != std::string::npos;
       at = text.find("0x1ea03c", at)) {
    text.replace(at, 8, "0x00a651");
    ++replaced;
  }
  EXPECT_EQ(replaced, 2u) << "maps/lab.map's green tape colour changed: update the test";
  return text;
}

class MountCalibrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("speedy-mount-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
               "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_ / "frames");
    map_path_ = folder_ / "teal.map";
    std::ofstream(map_path_) << tealLabText();
    map_ = world::loadMap(map_path_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  // `count` frames from the hidden camera, the robot placed by hand at the marked spot (+-10 mm
  // each way, +-1 deg), under slightly varying light with sensor noise. `turn_away_deg` turns the
  // robot so far that the rectangle leaves the view.
  void writeFrames(int count, int first = 0, double turn_away_deg = 0.0) {
    render::LabRenderer renderer(map_, robot::CameraModel(hiddenCamera()));
    const robot::Pose2D marked = mountTarget(map_, kDistanceMm).robot_pose;
    std::mt19937 random(11 + first);
    std::uniform_real_distribution<double> offset_mm(-10.0, 10.0);
    std::uniform_real_distribution<double> turn_deg(-1.0, 1.0);
    std::uniform_real_distribution<double> brightness(0.8, 1.2);
    for (int k = first; k < first + count; ++k) {
      const robot::Pose2D pose{marked.x_mm + offset_mm(random), marked.y_mm + offset_mm(random),
                               marked.heading_deg + turn_deg(random) + turn_away_deg};
      render::Lighting lighting;
      lighting.brightness = brightness(random);
      lighting.noise_sigma = 2.0;
      lighting.seed = static_cast<std::uint64_t>(k);
      const render::RenderOutput frame =
          renderer.render(pose, lighting, static_cast<std::uint64_t>(k), false);
      cv::imwrite((folder_ / "frames" / ("frame" + std::to_string(100 + k) + ".png")).string(),
                  frame.image_bgr);
    }
  }

  std::filesystem::path folder_;
  std::filesystem::path map_path_;
  world::LabMap map_;
};

TEST(MountTarget, PutsTheRobotOnTheStripsLineFacingAlongIt) {
  const world::LabMap map =
      world::loadMap(std::filesystem::path(SPEEDY_SOURCE_DIR) / "maps/lab.map");
  const MountTarget target = mountTarget(map, 700.0);
  // The rectangle spans y 4180..4360 at x 1790..2210; the strip runs north.
  EXPECT_NEAR(target.robot_pose.x_mm, 2000.0, 1e-9);
  EXPECT_NEAR(target.robot_pose.y_mm, 4180.0 - 700.0, 1e-9);
  EXPECT_NEAR(target.robot_pose.heading_deg, 90.0, 1e-9);
  ASSERT_EQ(target.corners_mm.size(), 4u);
  const std::vector<cv::Point3d> expected = {
      {700, 210, 0}, {700, -210, 0}, {880, -210, 0}, {880, 210, 0}};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(target.corners_mm[i].x, expected[i].x, 1e-9) << i;
    EXPECT_NEAR(target.corners_mm[i].y, expected[i].y, 1e-9) << i;
  }
  EXPECT_THROW(mountTarget(map, 0.0), CalibrationError);
  world::LabMap bare = map;
  bare.green.reset();
  EXPECT_THROW(mountTarget(bare, 700.0), CalibrationError);
}

// The pose from four exactly projected corners is the mount they were projected with.
TEST(MountFromCorners, InvertsTheCameraModel) {
  robot::CameraParams camera = hiddenCamera();
  camera.distortion = {};
  const robot::CameraModel model(camera);
  const world::LabMap map =
      world::loadMap(std::filesystem::path(SPEEDY_SOURCE_DIR) / "maps/lab.map");
  const MountTarget target = mountTarget(map, 700.0);
  std::vector<cv::Point2d> pixels;
  for (const cv::Point3d& c : target.corners_mm) {
    const Eigen::Vector2d pixel = *model.pixelOf(Eigen::Vector3d(c.x, c.y, c.z));
    pixels.emplace_back(pixel.x(), pixel.y());
  }
  double rms_px = 1.0;
  const robot::CameraMount found =
      mountFromCorners(target.corners_mm, pixels, camera.intrinsics, rms_px);
  EXPECT_LT(rms_px, 1e-6);
  EXPECT_NEAR(found.height_mm, camera.mount.height_mm, 1e-5);
  EXPECT_NEAR(found.ahead_of_centre_mm, camera.mount.ahead_of_centre_mm, 1e-5);
  EXPECT_NEAR(found.lateral_mm, camera.mount.lateral_mm, 1e-5);
  EXPECT_NEAR(found.tilt_down_deg, camera.mount.tilt_down_deg, 1e-6);
  EXPECT_NEAR(found.yaw_deg, camera.mount.yaw_deg, 1e-6);
  EXPECT_NEAR(found.roll_deg, camera.mount.roll_deg, 1e-6);
}

TEST_F(MountCalibrationTest, RecoversTheHiddenMountFromTenFrames) {
  writeFrames(10);
  MountCalibrationOptions options;
  options.distance_mm = kDistanceMm;
  const MountCalibration found =
      calibrateMount(calibrationImages(folder_ / "frames"), configuredCamera(), map_, options);
  const robot::CameraMount hidden = hiddenCamera().mount;
  EXPECT_EQ(found.used.size(), 10u);
  EXPECT_NEAR(found.mount.tilt_down_deg, hidden.tilt_down_deg, 0.5);
  EXPECT_NEAR(found.mount.height_mm, hidden.height_mm, 5.0);
  EXPECT_NEAR(found.mount.yaw_deg, hidden.yaw_deg, 1.0);
  EXPECT_NEAR(found.mount.roll_deg, hidden.roll_deg, 0.5);
  EXPECT_NEAR(found.mount.lateral_mm, hidden.lateral_mm, 10.0);
  // Not calibrated: kept from the configuration, the difference read as the placement's.
  EXPECT_EQ(found.mount.ahead_of_centre_mm, configuredCamera().mount.ahead_of_centre_mm);
  EXPECT_NEAR(found.found_ahead_of_centre_mm, hidden.ahead_of_centre_mm, 10.0);
  EXPECT_LT(found.corner_rms_px, 0.5);
  EXPECT_LT(found.placement_rms_px, 6.0);
}

// `speedy calibrate mount` through the real binary: it prints the mount and writes it into the
// configuration file, which then loads with the calibrated mount and the camera's lens kept.
TEST_F(MountCalibrationTest, TheCommandWritesTheCalibratedMountIntoTheConfiguration) {
  writeFrames(10);
  const std::filesystem::path camera_config = folder_ / "camera.toml";
  Config configured;
  configured.camera = configuredCamera();
  std::ofstream(camera_config) << toToml(configured);
  const std::filesystem::path written_path = folder_ / "calibrated.toml";
  const std::filesystem::path output_path = folder_ / "output.txt";
  const auto run = [&](const std::string& arguments) {
    const std::string command = std::string(SPEEDY_BINARY_DIR) + "/speedy calibrate mount " +
                                arguments + " > " + output_path.string() + " 2>&1";
    const int status = std::system(command.c_str());
    std::stringstream output;
    output << std::ifstream(output_path).rdbuf();
    return std::pair{WIFEXITED(status) ? WEXITSTATUS(status) : -1, output.str()};
  };
  const std::string common = "--images " + (folder_ / "frames").string() + " --map " +
                             map_path_.string() + " --config " + camera_config.string();
  const auto [status, output] =
      run(common + " --distance-mm 700 --write-config " + written_path.string());
  ASSERT_EQ(status, 0) << output;
  EXPECT_NE(output.find("rectangle found in 10 of 10 images"), std::string::npos) << output;
  EXPECT_NE(output.find("residual"), std::string::npos) << output;
  const Config written = loadConfig(written_path.string());
  const robot::CameraMount hidden = hiddenCamera().mount;
  EXPECT_NEAR(written.camera.mount.tilt_down_deg, hidden.tilt_down_deg, 0.5);
  EXPECT_NEAR(written.camera.mount.height_mm, hidden.height_mm, 5.0);
  EXPECT_NEAR(written.camera.mount.yaw_deg, hidden.yaw_deg, 1.0);
  EXPECT_EQ(written.camera.distortion.k1, configuredCamera().distortion.k1);

  // Measured from the robot's front instead of its centre: 250 mm too short.
  const auto [bad_status, bad_output] = run(common + " --distance-mm 450");
  EXPECT_NE(bad_status, 0);
  EXPECT_NE(bad_output.find("the robot was not where --distance-mm 450 says"), std::string::npos)
      << bad_output;

  std::filesystem::create_directories(folder_ / "empty");
  const auto [empty_status, empty_output] =
      run("--images " + (folder_ / "empty").string() + " --distance-mm 700");
  EXPECT_NE(empty_status, 0);
  EXPECT_NE(empty_output.find("no image files"), std::string::npos) << empty_output;
}

TEST_F(MountCalibrationTest, RefusesTooFewFramesShowingTheWholeRectangle) {
  writeFrames(3);
  writeFrames(3, 3, 40.0);  // the rectangle half out of view or gone
  MountCalibrationOptions options;
  options.distance_mm = kDistanceMm;
  try {
    calibrateMount(calibrationImages(folder_ / "frames"), configuredCamera(), map_, options);
    FAIL() << "calibrated from three frames";
  } catch (const CalibrationError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("found in 3 of 6 images; at least 5 are needed"), std::string::npos)
        << what;
    EXPECT_NE(what.find("frame103.png: "), std::string::npos) << what;
  }
}

TEST_F(MountCalibrationTest, RefusesAWrongDistance) {
  writeFrames(6);
  MountCalibrationOptions options;
  options.distance_mm = kDistanceMm + 60.0;
  try {
    calibrateMount(calibrationImages(folder_ / "frames"), configuredCamera(), map_, options);
    FAIL() << "calibrated with the robot 60 mm from where it stood";
  } catch (const CalibrationError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("the robot was not where --distance-mm 760 says"), std::string::npos)
        << what;
    EXPECT_NE(what.find("nearer"), std::string::npos) << what;
  }
}

TEST_F(MountCalibrationTest, RefusesAnUnreadableImageAndAnEmptyFolder) {
  EXPECT_THROW(calibrationImages(folder_ / "frames"), CalibrationError);
  writeFrames(5);
  std::ofstream(folder_ / "frames" / "frame999.png") << "not an image";
  MountCalibrationOptions options;
  options.distance_mm = kDistanceMm;
  try {
    calibrateMount(calibrationImages(folder_ / "frames"), configuredCamera(), map_, options);
    FAIL() << "accepted an unreadable image";
  } catch (const CalibrationError& error) {
    EXPECT_NE(std::string(error.what()).find("frame999.png: cannot read the image"),
              std::string::npos)
        << error.what();
  }
}

TEST_F(MountCalibrationTest, RefusesAnImageOfAnotherSizeThanTheCamera) {
  writeFrames(5);
  cv::imwrite((folder_ / "frames" / "wide.png").string(),
              cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128)));
  MountCalibrationOptions options;
  options.distance_mm = kDistanceMm;
  try {
    calibrateMount(calibrationImages(folder_ / "frames"), configuredCamera(), map_, options);
    FAIL() << "accepted an image of another size";
  } catch (const CalibrationError& error) {
    EXPECT_NE(std::string(error.what())
                  .find("wide.png: 640x480 pixels where [camera.intrinsics] says 320x240"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace speedy::engine
