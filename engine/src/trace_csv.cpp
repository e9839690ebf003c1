#include "speedy/engine/trace_csv.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

namespace speedy::engine {

const std::vector<std::string> kTraceCsvColumns = {
    "time_s",    "state",        "true_x_mm",        "true_y_mm",    "true_heading_deg",
    "odom_x_mm", "odom_y_mm",    "odom_heading_deg", "landmark",     "obs_x",
    "obs_y",     "cmd_vel_mm_s", "cmd_heading_deg",  "left_stalled", "right_stalled",
    "est_x_mm",  "est_y_mm",     "est_heading_deg",  "est_std_mm",   "est_converged",
    "events"};

namespace {

long whole(double value) { return std::lround(value); }

// nav.jsonl (see trace_csv.hpp) of `trace`, empty when no row has particles or a path.
std::string navJsonl(const std::vector<TraceRow>& trace) {
  std::string text;
  nlohmann::json last_particles = nlohmann::json::array(), last_path = nlohmann::json::array();
  double last_particles_s = -kNavParticlesEveryS;
  for (std::size_t index = 0; index < trace.size(); ++index) {
    const TraceRow& row = trace[index];
    nlohmann::json particles = particlesJson(row.particles), path = pathJson(row.path);
    const bool particles_due =
        particles != last_particles &&
        (row.time_s - last_particles_s >= kNavParticlesEveryS || index + 1 == trace.size());
    const bool path_changed = path != last_path;
    if (!particles_due && !path_changed) continue;
    text += fmt::format("{{\"t\":{:.2f}", row.time_s);
    if (particles_due) {
      text += ",\"particles\":" + particles.dump();
      last_particles = std::move(particles);
      last_particles_s = row.time_s;
    }
    if (path_changed) {
      text += ",\"path\":" + path.dump();
      last_path = std::move(path);
    }
    text += "}\n";
  }
  return text;
}

}  // namespace

nlohmann::json particlesJson(const std::vector<robot::Pose2D>& particles) {
  nlohmann::json json = nlohmann::json::array();
  for (const robot::Pose2D& particle : particles) {
    json.push_back({whole(particle.x_mm), whole(particle.y_mm), whole(particle.heading_deg)});
  }
  return json;
}

nlohmann::json pathJson(const std::vector<world::Point2>& path) {
  nlohmann::json json = nlohmann::json::array();
  for (const world::Point2& point : path) json.push_back({whole(point.x_mm), whole(point.y_mm)});
  return json;
}

void writeTraceCsv(const std::filesystem::path& path, const TrialResult& result) {
  const std::filesystem::path nav_path = path.parent_path() / kNavJsonlName;
  const std::string nav = navJsonl(result.trace);
  if (nav.empty()) {
    std::error_code ignored;
    std::filesystem::remove(nav_path, ignored);
  } else {
    std::ofstream nav_out(nav_path);
    nav_out << nav;
    if (!nav_out) throw std::runtime_error("cannot write " + nav_path.string());
  }
  std::ofstream out(path);
  out << fmt::format("{}\n", fmt::join(kTraceCsvColumns, ","));
  for (const TraceRow& row : result.trace) {
    std::string events;
    for (const controller::DockingEvent event : row.events) {
      events += (events.empty() ? "" : ";") + controller::toString(event);
    }
    out << fmt::format(
        "{:.2f},{},{:.1f},{:.1f},{:.2f},{:.1f},{:.1f},{:.2f},{},{},{},{:.1f},{:.2f},{},{},{:.1f},"
        "{:.1f},{:.2f},{:.1f},{},{}\n",
        row.time_s, controller::toString(row.state), row.true_pose.x_mm, row.true_pose.y_mm,
        row.true_pose.heading_deg, row.odometry.x_mm, row.odometry.y_mm, row.odometry.heading_deg,
        row.landmark, row.obs_x, row.obs_y, row.cmd_vel_mm_s, row.cmd_heading_deg,
        int(row.left_stalled), int(row.right_stalled), row.estimate.x_mm, row.estimate.y_mm,
        row.estimate.heading_deg, row.estimate_std_mm, int(row.estimate_converged), events);
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace speedy::engine
