#include "speedy/engine/replay.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <opencv2/videoio.hpp>

#include "speedy/controller/vision_types.hpp"
#include "speedy/engine/trace_csv.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::engine {

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  for (std::string field; std::getline(stream, field, ',');) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// One trace.csv row by column name.
class Row {
 public:
  Row(const std::map<std::string, std::size_t>& columns, std::vector<std::string> fields,
      std::string where)
      : columns_(columns), fields_(std::move(fields)), where_(std::move(where)) {}

  const std::string& text(const std::string& column) const { return fields_[columns_.at(column)]; }
  double number(const std::string& column) const {
    const std::string& field = text(column);
    char* end = nullptr;
    const double value = std::strtod(field.c_str(), &end);
    if (field.empty() || end != field.c_str() + field.size()) {
      throw std::runtime_error(where_ + ": " + column + " '" + field + "' is not a number");
    }
    return value;
  }
  nlohmann::json pose(const std::string& prefix) const {
    const double x = number(prefix + "_x_mm"), y = number(prefix + "_y_mm"),
                 h = number(prefix + "_heading_deg");
    if (std::isnan(x) || std::isnan(y) || std::isnan(h)) return nullptr;
    return {{"x", x}, {"y", y}, {"h", h}};
  }

 private:
  const std::map<std::string, std::size_t>& columns_;
  std::vector<std::string> fields_;
  std::string where_;
};

nlohmann::json cycleOf(const Row& row) {
  nlohmann::json json;
  json["trial"] = 1;
  json["t"] = row.number("time_s");
  json["state"] = row.text("state");
  json["true"] = row.pose("true");
  json["odom"] = row.pose("odom");
  if (json["odom"].is_null()) json["odom"] = json["true"];
  nlohmann::json estimate = row.pose("est");
  if (!estimate.is_null()) {
    estimate["std"] = row.number("est_std_mm");
    estimate["converged"] = row.number("est_converged") != 0;
  }
  json["est"] = estimate;
  json["landmark"] = row.text("landmark");
  const int obs_x = static_cast<int>(row.number("obs_x"));
  const int obs_y = static_cast<int>(row.number("obs_y"));
  const bool seen = obs_x != controller::kNotSeen || obs_y != controller::kNotSeen;
  json["obs"] = {
      {"x", obs_x}, {"y", obs_y}, {"seen", seen}, {"confidence", nullptr}, {"fresh", true}};
  json["strip_x"] = row.text("landmark") == "yellow" && seen ? nlohmann::json(obs_x) : nullptr;
  json["cmd_vel"] = row.number("cmd_vel_mm_s");
  json["cmd_heading"] = row.number("cmd_heading_deg");
  json["heading_error"] = json["odom"].is_null()
                              ? nlohmann::json()
                              : nlohmann::json(robot::wrapDeg(row.number("cmd_heading_deg") -
                                                              json["odom"]["h"].get<double>()));
  json["stall"] = {row.number("left_stalled") != 0, row.number("right_stalled") != 0};
  nlohmann::json events = nlohmann::json::array();
  std::stringstream stream(row.text("events"));
  for (std::string event; std::getline(stream, event, ';');) events.push_back(event);
  json["events"] = events;
  for (const char* absent :
       {"vel", "rot_vel", "battery_v", "sonar", "actions", "firings", "resolved", "commands"}) {
    json[absent] = nullptr;
  }
  return json;
}

// One nav.jsonl line (trace_csv.hpp): the cycle time and what changed there.
struct NavLine {
  double t = 0.0;
  nlohmann::json particles;  // null: unchanged
  nlohmann::json path;       // null: unchanged
};

std::vector<NavLine> readNavJsonl(const std::filesystem::path& path) {
  std::vector<NavLine> lines;
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot read it");
  int line_number = 0;
  for (std::string text; std::getline(in, text);) {
    ++line_number;
    if (text.empty()) continue;
    const std::string where = path.string() + ":" + std::to_string(line_number);
    const nlohmann::json json = nlohmann::json::parse(text, nullptr, false);
    if (json.is_discarded() || !json.is_object()) {
      throw std::runtime_error(where + ": not a JSON object");
    }
    if (!json.contains("t") || !json["t"].is_number()) {
      throw std::runtime_error(where + ": no number 't' (the cycle's time_s)");
    }
    NavLine line;
    line.t = json["t"].get<double>();
    if (!lines.empty() && line.t < lines.back().t) {
      throw std::runtime_error(where + ": t " + std::to_string(line.t) +
                               " s is before the line above");
    }
    for (const auto& [key, target] :
         {std::pair{"particles", &line.particles}, std::pair{"path", &line.path}}) {
      if (!json.contains(key)) continue;
      if (!json[key].is_array()) throw std::runtime_error(where + ": '" + key + "' is not a list");
      *target = json[key];
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

// Puts each line's particles and path on the cycle whose time it names (the trace's 0.01 s
// precision), or the next one; the page holds them on the cycles after (see replay.hpp).
void addNav(nlohmann::json& cycles, const std::vector<NavLine>& lines) {
  constexpr double kTimeSlackS = 0.005;
  std::size_t next = 0;
  for (nlohmann::json& cycle : cycles) {
    for (; next < lines.size() && lines[next].t <= cycle["t"].get<double>() + kTimeSlackS; ++next) {
      if (!lines[next].particles.is_null()) cycle["particles"] = lines[next].particles;
      if (!lines[next].path.is_null()) cycle["path"] = lines[next].path;
    }
  }
}

}  // namespace

ReplayFolder readReplayFolder(const std::filesystem::path& dir) {
  ReplayFolder folder;
  folder.dir = dir;
  const std::filesystem::path result_path = dir / "result.json";
  std::ifstream result_in(result_path);
  if (!result_in) {
    throw std::runtime_error(result_path.string() +
                             ": cannot read it (give a `speedy dock --out DIR` folder)");
  }
  folder.result = nlohmann::json::parse(result_in, nullptr, false);
  if (folder.result.is_discarded() || !folder.result.is_object()) {
    throw std::runtime_error(result_path.string() + ": not a JSON object");
  }

  const std::filesystem::path trace_path = dir / "trace.csv";
  std::ifstream trace_in(trace_path);
  if (!trace_in) throw std::runtime_error(trace_path.string() + ": cannot read it");
  std::string header;
  std::getline(trace_in, header);
  std::map<std::string, std::size_t> columns;
  const std::vector<std::string> names = splitCsv(header);
  for (std::size_t index = 0; index < names.size(); ++index) columns[names[index]] = index;
  for (const std::string& column : kTraceCsvColumns) {
    if (!columns.count(column)) {
      throw std::runtime_error(trace_path.string() + ":1: no column '" + column + "'");
    }
  }
  int line_number = 1;
  for (std::string line; std::getline(trace_in, line);) {
    ++line_number;
    if (line.empty()) continue;
    const std::string where = trace_path.string() + ":" + std::to_string(line_number);
    std::vector<std::string> fields = splitCsv(line);
    if (fields.size() != names.size()) {
      throw std::runtime_error(where + ": " + std::to_string(fields.size()) + " fields, the " +
                               "header has " + std::to_string(names.size()));
    }
    folder.cycles.push_back(cycleOf(Row(columns, std::move(fields), where)));
  }
  if (folder.cycles.empty()) throw std::runtime_error(trace_path.string() + ": no rows");
  const std::filesystem::path nav_path = dir / kNavJsonlName;
  addNav(folder.cycles,
         std::filesystem::exists(nav_path) ? readNavJsonl(nav_path) : std::vector<NavLine>{});
  if (std::filesystem::exists(dir / "camera.avi")) folder.video = dir / "camera.avi";
  return folder;
}

struct VideoFrames::Impl {
  std::mutex mutex;
  cv::VideoCapture capture;
  int count = 0;
  int next = 0;  // the index the capture reads next
};

VideoFrames::VideoFrames(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  if (!impl_->capture.open(path.string(), cv::CAP_ANY) || !impl_->capture.isOpened()) {
    throw std::runtime_error(path.string() + ": cannot open the video");
  }
  impl_->count = static_cast<int>(impl_->capture.get(cv::CAP_PROP_FRAME_COUNT));
}

VideoFrames::~VideoFrames() = default;

int VideoFrames::count() const { return impl_->count; }

cv::Mat VideoFrames::frame(int index) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (index < 0 || index >= impl_->count) return {};
  if (index != impl_->next) {
    impl_->capture.set(cv::CAP_PROP_POS_FRAMES, index);
    impl_->next = index;
  }
  cv::Mat image;
  if (!impl_->capture.read(image)) return {};
  ++impl_->next;
  return image;
}

}  // namespace speedy::engine
