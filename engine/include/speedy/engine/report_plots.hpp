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

// The trace of `result` over `map` (the true path, or the odometry where no truth is known), with
// its start and final pose, axes in metres and a legend of the states; throws std::runtime_error
// naming `path`.
void writeTrajectoryPicture(const std::filesystem::path& path, const world::LabMap& map,
                            const TrialResult& result);
// The same picture as PNG bytes.
std::vector<unsigned char> trajectoryPng(const world::LabMap& map, const TrialResult& result);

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
