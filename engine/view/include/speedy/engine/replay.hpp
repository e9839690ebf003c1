#pragma once
// `speedy view --replay DIR`: a `speedy dock --out DIR` folder (or one `speedy batch --keep-traces`
// wrote) read back for the viewer: trace.csv as the page's cycles, with the navigate profile's
// particles and path from nav.jsonl when the folder has it, result.json, and camera.avi's frames by
// index when the folder has the video.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

namespace speedy::engine {

struct ReplayFolder {
  std::filesystem::path dir;
  nlohmann::json result;  // result.json
  // One object per trace row, in cycleJson()'s form (view_state.hpp); what the trace does not hold
  // (measured speed, sonar, battery, actions, resolver) is null. "particles" and "path" (nav.jsonl) are
  // only on the rows where they changed, as the file has them: the page holds each until the next
  // row that has it (a copy on every row made a 100 s trial's replay take 67 MB more memory here
  // and 3.7 MB instead of 0.8 MB to the page).
  nlohmann::json cycles = nlohmann::json::array();
  std::optional<std::filesystem::path> video;  // camera.avi, when there
};

// Reads DIR/result.json, DIR/trace.csv and DIR/nav.jsonl when there (and notes DIR/camera.avi).
// Throws std::runtime_error naming the file, and for trace.csv and nav.jsonl the line (and column),
// that is missing or not what `speedy dock --out` writes.
ReplayFolder readReplayFolder(const std::filesystem::path& dir);

// The frames of a video by index (decoded on demand; one reader, safe from several threads).
class VideoFrames {
 public:
  // Throws std::runtime_error naming the file when it cannot be opened.
  explicit VideoFrames(const std::filesystem::path& path);
  ~VideoFrames();
  int count() const;
  // Frame `index` (0 .. count()-1); empty when it cannot be decoded.
  cv::Mat frame(int index);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace speedy::engine
