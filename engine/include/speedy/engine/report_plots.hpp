#pragma once
// The pictures of the reports: a trial's trajectory coloured by controller state (`speedy dock
// --out`), and a batch's heat maps over start positions (`speedy batch`, `speedy merge`).

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "speedy/controller/docking_actions.hpp"
#include "speedy/engine/trial.hpp"
#include "speedy/engine/trial_record.hpp"
#include "speedy/world/lab_map.hpp"

namespace speedy::engine {

// BGR, one per controller state: search in greys, approach in greens, alignment in orange,
// following in blues, losses in red.
cv::Scalar stateColor(controller::DockingState state);

// A path the navigate profile planned (CycleRecord::path, map frame) and the trial time it was
// first followed at.
struct PlannedPath {
  double time_s = 0.0;
  std::vector<world::Point2> waypoints;
};

// Collects the distinct planned paths of a trial from its cycles (TrialSettings::on_cycle): a path
// is kept when it differs from the last one kept; an empty path (none being followed) is not kept.
class PlannedPathRecorder {
 public:
  void add(double time_s, const std::vector<world::Point2>& waypoints);
  const std::vector<PlannedPath>& paths() const { return paths_; }

 private:
  std::vector<PlannedPath> paths_;
};

// The trace of `result` over `map` (the true path, or the odometry where no truth is known; broken
// where the robot jumped, as when kidnapped), with its start and final pose, axes in metres and a
// legend of the states. The navigate profile's estimate where it had converged (TraceRow::estimate)
// is drawn beside the true path, and `planned` (dashed), each with its legend entry when there is
// one. Throws std::runtime_error naming `path`.
void writeTrajectoryPicture(const std::filesystem::path& path, const world::LabMap& map,
                            const TrialResult& result,
                            const std::vector<PlannedPath>& planned = {});
// The same picture as PNG bytes.
std::vector<unsigned char> trajectoryPng(const world::LabMap& map, const TrialResult& result,
                                         const std::vector<PlannedPath>& planned = {});

// A jump of the true pose larger than this between two cycles is not driven (the robot was moved):
// the drawn path breaks there.
inline constexpr double kPathJumpMm = 300.0;

// The side of a heat map's cell.
inline constexpr double kHeatCellMm = 500.0;

// One heat map cell: the square of side kHeatCellMm centred at (x_mm, y_mm) on a grid from the
// map's min_pos, and the trials that started in it.
struct HeatCell {
  double x_mm = 0.0;
  double y_mm = 0.0;
  int trials = 0;
  int docked = 0;
  std::vector<double> dock_times_s;  // of the docked ones
};
// The cells of `records` that hold at least one start pose (records without one are left out).
std::vector<HeatCell> heatCells(const world::LabMap& map, const std::vector<TrialRecord>& records);
// The largest median time to dock over `cells` (1 s when none docked): the red end of the time
// heat map's scale.
double slowestCellMedianS(const std::vector<HeatCell>& cells);

// heatmap_success.png (DOCKED share per start cell) and heatmap_time.png (median time to dock per
// start cell) of `records` on `map`, in `out_dir`, each with its colour scale. Failed trials (no
// start pose) are left out.
void writeHeatMaps(const std::filesystem::path& out_dir, const world::LabMap& map,
                   const std::vector<TrialRecord>& records);

}  // namespace speedy::engine
