#include "speedy/engine/trace_csv.hpp"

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

void writeTraceCsv(const std::filesystem::path& path, const TrialResult& result) {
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
