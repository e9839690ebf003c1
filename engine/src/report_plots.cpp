#include "speedy/engine/report_plots.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "speedy/engine/batch_stats.hpp"
#include "speedy/engine/lab_plot.hpp"

namespace speedy::engine {

cv::Scalar stateColor(controller::DockingState state) {
  using controller::DockingState;
  switch (state) {
    case DockingState::kWander: return {140, 140, 140};
    case DockingState::kPanRotation: return {60, 60, 60};
    case DockingState::kGoToGreen: return {0, 170, 0};
    case DockingState::kGreenLost: return {0, 0, 230};
    case DockingState::kNearGreen: return {0, 110, 0};
    case DockingState::kSearchYellow: return {0, 140, 255};
    case DockingState::kStopBeforeKeep: return {0, 80, 160};
    case DockingState::kKeepYellow: return {220, 120, 0};
    case DockingState::kYellowLost: return {160, 0, 200};
    case DockingState::kNavigate: return {200, 200, 0};
    case DockingState::kDocked: return {120, 60, 0};
    case DockingState::kGaveUp: return {0, 0, 0};
  }
  return {200, 0, 200};
}

void writeTrajectoryPicture(const std::filesystem::path& path, const world::LabMap& map,
                            const TrialResult& result) {
  LabPlot plot(map);
  std::vector<robot::Pose2D> poses;
  std::vector<cv::Scalar> colors;
  std::vector<controller::DockingState> legend_states;
  for (const TraceRow& row : result.trace) {
    // Without ground truth (a real robot) the path is the robot's own odometry.
    poses.push_back(std::isnan(row.true_pose.x_mm) ? row.odometry : row.true_pose);
    colors.push_back(stateColor(row.state));
    if (std::find(legend_states.begin(), legend_states.end(), row.state) == legend_states.end()) {
      legend_states.push_back(row.state);
    }
  }
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (const controller::DockingState state : legend_states) {
    legend.emplace_back(controller::toString(state), stateColor(state));
  }
  plot.drawPath(poses, colors);
  if (result.start_pose) plot.drawMarker(*result.start_pose, cv::Scalar(255, 0, 0), "start");
  if (result.final_pose) {
    plot.drawRobot(*result.final_pose, cv::Scalar(0, 0, 0));
    plot.drawMarker(*result.final_pose, cv::Scalar(0, 0, 0), toString(result.outcome));
  }
  plot.drawLegend(legend);
  plot.save(path.string());
}

void writeHeatMaps(const std::filesystem::path& out_dir, const world::LabMap& map,
                   const std::vector<TrialRecord>& records) {
  struct Cell {
    int trials = 0;
    int docked = 0;
    std::vector<double> dock_times_s;
  };
  std::map<std::pair<int, int>, Cell> cells;
  for (const TrialRecord& record : records) {
    if (!record.result.start_pose) continue;
    const robot::Pose2D& start = *record.result.start_pose;
    Cell& cell =
        cells[{static_cast<int>(std::floor((start.x_mm - map.min_pos.x_mm) / kHeatCellMm)),
               static_cast<int>(std::floor((start.y_mm - map.min_pos.y_mm) / kHeatCellMm))}];
    ++cell.trials;
    if (record.result.outcome == Outcome::kDocked) {
      ++cell.docked;
      if (record.result.time_to_dock_s) cell.dock_times_s.push_back(*record.result.time_to_dock_s);
    }
  }
  double slowest_s = 1.0;
  for (const auto& [key, cell] : cells) {
    if (!cell.dock_times_s.empty())
      slowest_s = std::max(slowest_s, percentile(cell.dock_times_s, 50));
  }
  LabPlot success(map);
  LabPlot time(map);
  for (const auto& [key, cell] : cells) {
    const double x_mm = map.min_pos.x_mm + (key.first + 0.5) * kHeatCellMm;
    const double y_mm = map.min_pos.y_mm + (key.second + 0.5) * kHeatCellMm;
    success.fillCell(x_mm, y_mm, kHeatCellMm, successColor(double(cell.docked) / cell.trials), 0.6);
    if (!cell.dock_times_s.empty()) {
      // Fast = green, slow = red, relative to the slowest cell's median.
      const double median_s = percentile(cell.dock_times_s, 50);
      time.fillCell(x_mm, y_mm, kHeatCellMm, successColor(1.0 - median_s / slowest_s), 0.6);
    }
  }
  success.drawLegend({{"0 % docked", successColor(0.0)},
                      {"50 %", successColor(0.5)},
                      {"100 % docked (by start cell, 0.5 m)", successColor(1.0)}});
  time.drawLegend(
      {{"fast", successColor(1.0)},
       {fmt::format("median time to dock, slowest cell {:.0f} s", slowest_s), successColor(0.0)}});
  success.save((out_dir / "heatmap_success.png").string());
  time.save((out_dir / "heatmap_time.png").string());
}

}  // namespace speedy::engine
