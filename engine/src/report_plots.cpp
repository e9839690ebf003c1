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

namespace {

// The estimate's and the planned paths' colours (BGR): apart from every state's.
const cv::Scalar kEstimateColor(255, 0, 255);
const cv::Scalar kPlannedColor(255, 90, 40);

// `poses` split where consecutive ones are more than kPathJumpMm apart (or where `keep` is false).
std::vector<std::vector<std::size_t>> unbrokenRuns(const std::vector<robot::Pose2D>& poses,
                                                   const std::vector<bool>& keep) {
  std::vector<std::vector<std::size_t>> runs;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!keep[i]) {
      if (!runs.empty() && !runs.back().empty()) runs.emplace_back();
      continue;
    }
    const bool jumped = !runs.empty() && !runs.back().empty() &&
                        std::hypot(poses[i].x_mm - poses[runs.back().back()].x_mm,
                                   poses[i].y_mm - poses[runs.back().back()].y_mm) > kPathJumpMm;
    if (runs.empty() || jumped) runs.emplace_back();
    runs.back().push_back(i);
  }
  return runs;
}

LabPlot trajectoryPlot(const world::LabMap& map, const TrialResult& result,
                       const std::vector<PlannedPath>& planned) {
  LabPlot plot(map);
  std::vector<robot::Pose2D> poses;
  std::vector<cv::Scalar> colors;
  std::vector<robot::Pose2D> estimates;
  std::vector<bool> converged;
  std::vector<controller::DockingState> legend_states;
  for (const TraceRow& row : result.trace) {
    // Without ground truth (a real robot) the path is the robot's own odometry.
    poses.push_back(std::isnan(row.true_pose.x_mm) ? row.odometry : row.true_pose);
    colors.push_back(stateColor(row.state));
    estimates.push_back(row.estimate);
    converged.push_back(row.estimate_converged && !std::isnan(row.estimate.x_mm));
    if (std::find(legend_states.begin(), legend_states.end(), row.state) == legend_states.end()) {
      legend_states.push_back(row.state);
    }
  }
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (const controller::DockingState state : legend_states) {
    legend.emplace_back(controller::toString(state), stateColor(state));
  }
  for (const PlannedPath& path : planned) plot.drawDashedPolyline(path.waypoints, kPlannedColor);
  if (!planned.empty()) legend.emplace_back("planned path (dashed)", kPlannedColor);
  bool any_estimate = false;
  for (const std::vector<std::size_t>& run : unbrokenRuns(estimates, converged)) {
    std::vector<world::Point2> points;
    for (const std::size_t i : run) points.push_back({estimates[i].x_mm, estimates[i].y_mm});
    plot.drawPolyline(points, kEstimateColor, 1);
    any_estimate = any_estimate || !points.empty();
  }
  if (any_estimate) legend.emplace_back("estimate (converged)", kEstimateColor);
  const std::vector<std::vector<std::size_t>> true_runs =
      unbrokenRuns(poses, std::vector<bool>(poses.size(), true));
  for (const std::vector<std::size_t>& run : true_runs) {
    std::vector<robot::Pose2D> run_poses;
    std::vector<cv::Scalar> run_colors;
    for (const std::size_t i : run) {
      run_poses.push_back(poses[i]);
      run_colors.push_back(colors[i]);
    }
    plot.drawPath(run_poses, run_colors);
  }
  for (std::size_t i = 1; i < true_runs.size(); ++i) {
    plot.drawMarker(poses[true_runs[i].front()], cv::Scalar(0, 0, 200), "put down");
  }
  if (result.start_pose) plot.drawMarker(*result.start_pose, cv::Scalar(255, 0, 0), "start");
  if (result.final_pose) {
    plot.drawRobot(*result.final_pose, cv::Scalar(0, 0, 0));
    plot.drawMarker(*result.final_pose, cv::Scalar(0, 0, 0), toString(result.outcome));
  }
  plot.drawLegend(legend);
  return plot;
}

}  // namespace

void PlannedPathRecorder::add(double time_s, const std::vector<world::Point2>& waypoints) {
  if (waypoints.empty()) return;
  if (!paths_.empty()) {
    const std::vector<world::Point2>& last = paths_.back().waypoints;
    const bool same = last.size() == waypoints.size() &&
                      std::equal(last.begin(), last.end(), waypoints.begin(),
                                 [](const world::Point2& a, const world::Point2& b) {
                                   return a.x_mm == b.x_mm && a.y_mm == b.y_mm;
                                 });
    if (same) return;
  }
  paths_.push_back({time_s, waypoints});
}

void writeTrajectoryPicture(const std::filesystem::path& path, const world::LabMap& map,
                            const TrialResult& result, const std::vector<PlannedPath>& planned) {
  trajectoryPlot(map, result, planned).save(path.string());
}

std::vector<unsigned char> trajectoryPng(const world::LabMap& map, const TrialResult& result,
                                         const std::vector<PlannedPath>& planned) {
  return trajectoryPlot(map, result, planned).encodePng();
}

std::vector<HeatCell> heatCells(const world::LabMap& map, const std::vector<TrialRecord>& records) {
  std::map<std::pair<long, long>, HeatCell> cells;
  for (const TrialRecord& record : records) {
    if (!record.result.start_pose) continue;
    const robot::Pose2D& start = *record.result.start_pose;
    const long column =
        static_cast<long>(std::floor((start.x_mm - map.min_pos.x_mm) / kHeatCellMm));
    const long row = static_cast<long>(std::floor((start.y_mm - map.min_pos.y_mm) / kHeatCellMm));
    HeatCell& cell = cells[{column, row}];
    cell.x_mm = map.min_pos.x_mm + (column + 0.5) * kHeatCellMm;
    cell.y_mm = map.min_pos.y_mm + (row + 0.5) * kHeatCellMm;
    ++cell.trials;
    if (record.result.outcome == Outcome::kDocked) {
      ++cell.docked;
      if (record.result.time_to_dock_s) cell.dock_times_s.push_back(*record.result.time_to_dock_s);
    }
  }
  std::vector<HeatCell> list;
  for (auto& [key, cell] : cells) list.push_back(std::move(cell));
  return list;
}

double slowestCellMedianS(const std::vector<HeatCell>& cells) {
  double slowest_s = 1.0;
  for (const HeatCell& cell : cells) {
    if (!cell.dock_times_s.empty())
      slowest_s = std::max(slowest_s, percentile(cell.dock_times_s, 50));
  }
  return slowest_s;
}

namespace {

// The heat maps' cells are blended over the map at this opacity; their scales show the same tint.
constexpr double kHeatAlpha = 0.6;

cv::Scalar overWhite(const cv::Scalar& color_bgr) {
  return color_bgr * kHeatAlpha + cv::Scalar(255, 255, 255) * (1.0 - kHeatAlpha);
}

}  // namespace

void writeHeatMaps(const std::filesystem::path& out_dir, const world::LabMap& map,
                   const std::vector<TrialRecord>& records) {
  const std::vector<HeatCell> cells = heatCells(map, records);
  const double slowest_s = slowestCellMedianS(cells);
  LabPlot success(map);
  LabPlot time(map);
  for (const HeatCell& cell : cells) {
    success.fillCell(cell.x_mm, cell.y_mm, kHeatCellMm,
                     successColor(double(cell.docked) / cell.trials), kHeatAlpha);
    if (!cell.dock_times_s.empty()) {
      // Fast = green, slow = red, relative to the slowest cell's median.
      const double median_s = percentile(cell.dock_times_s, 50);
      time.fillCell(cell.x_mm, cell.y_mm, kHeatCellMm, successColor(1.0 - median_s / slowest_s),
                    kHeatAlpha);
    }
  }
  const std::string cell_text = fmt::format("per {:g} m start cell", kHeatCellMm / 1000.0);
  success.drawColorScale(
      "share of trials docked, " + cell_text + " (blank: no trial started there)",
      [](double fraction) { return overWhite(successColor(fraction)); },
      {{0.0, "0 %"}, {0.25, "25 %"}, {0.5, "50 %"}, {0.75, "75 %"}, {1.0, "100 %"}});
  time.drawColorScale("median time to dock (s), " + cell_text + " (blank: none docked)",
                      [](double fraction) { return overWhite(successColor(1.0 - fraction)); },
                      {{0.0, "0"},
                       {0.5, fmt::format("{:.0f}", slowest_s / 2.0)},
                       {1.0, fmt::format("{:.0f}", slowest_s)}});
  success.save((out_dir / "heatmap_success.png").string());
  time.save((out_dir / "heatmap_time.png").string());
}

}  // namespace speedy::engine
