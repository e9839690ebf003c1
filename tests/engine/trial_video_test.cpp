// `speedy dock --video`: the camera view it writes is what the detector saw. Under randomized
// realism every frame of the video, run through the trial's detector, gives the observation the
// trace logged for its cycle, and the frames are not the clean render of the same poses.

#include <unistd.h>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "speedy/controller/vision/detector.hpp"
#include "speedy/controller/vision/landmark_detector.hpp"
#include "speedy/engine/sim_trial.hpp"
#include "speedy/world/map_loader.hpp"
#include "support/test_files.hpp"

namespace speedy::engine {
namespace {

using test::freshDir;

const std::string kLabMap = std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map";
// The green rectangle of lab.map is centred at (2000, 4270): in view from the first frame on.
constexpr robot::Pose2D kFacingGreenFromOneMetre{2000.0, 3270.0, 90.0};
constexpr std::uint64_t kSeed = 4;

std::vector<cv::Mat> readFrames(const std::filesystem::path& video_path) {
  cv::VideoCapture video(video_path.string());
  EXPECT_TRUE(video.isOpened()) << video_path;
  std::vector<cv::Mat> frames;
  for (cv::Mat frame; video.read(frame);) frames.push_back(frame.clone());
  return frames;
}

struct RecordedTrial {
  TrialResult result;
  std::vector<cv::Mat> frames;
};

RecordedTrial recordTrial(const world::LabMap& map, const TrialRealism& realism,
                          const std::string& name) {
  SimTrialConfig trial;
  trial.start = kFacingGreenFromOneMetre;
  trial.seed = kSeed;
  trial.realism = realism;
  trial.keep_trace = true;
  trial.limits.max_time_s = 15.0;
  trial.video_path = freshDir(name) / "camera.avi";
  SimTrialRunner runner(map);
  RecordedTrial recorded;
  recorded.result = runner.run(trial);
  recorded.frames = readFrames(*trial.video_path);
  return recorded;
}

TEST(TrialVideo, UnderRandomizedRealismTheVideoIsWhatTheDetectorSaw) {
  const world::LabMap map = world::loadMap(kLabMap);
  const Config config;
  RealismPlan plan;
  plan.mode = RealismMode::kRandomized;
  // Without dropped frames frame i is cycle i's.
  plan.factors.camera &= ~render::factorBit(render::CameraRealismFactor::kDroppedFrames);
  const TrialRealism realism = drawTrialRealism(plan, config.realism, kSeed);
  const RecordedTrial randomized = recordTrial(map, realism, "randomized");
  const std::vector<TraceRow>& trace = randomized.result.trace;
  // Every cycle grabs a frame (the trial's last grab may come after its last logged cycle).
  ASSERT_GE(randomized.frames.size(), trace.size());
  ASSERT_LE(randomized.frames.size(), trace.size() + 1);

  const auto detector = makeDetector(config, controller::vision::DetectorKind::kImproved, map);
  std::size_t seen = 0;
  std::size_t agreeing = 0;
  for (std::size_t cycle = 0; cycle < trace.size(); ++cycle) {
    const controller::vision::LandmarkDetection detection =
        detector->detect(randomized.frames[cycle]);
    const robot::Observation& observation =
        trace[cycle].landmark == "yellow" ? detection.yellow : detection.green;
    if (trace[cycle].obs_x != controller::kNotSeen) ++seen;
    // The video is MJPEG: its compression may move a blob's centroid by a unit.
    if (std::abs(observation.x - trace[cycle].obs_x) <= 1 &&
        std::abs(observation.y - trace[cycle].obs_y) <= 1) {
      ++agreeing;
    }
  }
  EXPECT_GE(seen, trace.size() / 2) << "the landmark should be in view for most of the trial";
  EXPECT_GE(static_cast<double>(agreeing), 0.95 * static_cast<double>(trace.size()))
      << agreeing << " of " << trace.size() << " frames give the trace's observation";

  // The same start and seed without realism: the first frames (the same pose) differ, so the
  // video holds the webcam's view, not the renderer's.
  const RecordedTrial nominal = recordTrial(map, TrialRealism{}, "nominal");
  ASSERT_FALSE(nominal.frames.empty());
  cv::Mat difference;
  cv::absdiff(randomized.frames.front(), nominal.frames.front(), difference);
  const cv::Scalar mean_difference = cv::mean(difference);
  EXPECT_GT((mean_difference[0] + mean_difference[1] + mean_difference[2]) / 3.0, 5.0)
      << "the randomized trial's first frame looks like the nominal render";
}

}  // namespace
}  // namespace speedy::engine
