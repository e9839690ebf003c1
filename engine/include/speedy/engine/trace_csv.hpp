#pragma once
// A trial's trace as CSV (trace.csv of `speedy dock --out` and `speedy batch --keep-traces`): one
// row per controller cycle, the columns of kTraceCsvColumns. `speedy view --replay` reads it back
// by column name.
//
// The navigate profile's particle sample and planned path (TraceRow::particles, ::path) do not fit
// a row: they go beside trace.csv in nav.jsonl, one JSON object a line,
//   {"t":12.30,"particles":[[x_mm,y_mm,heading_deg],...],"path":[[x_mm,y_mm],...]}
// with t the cycle's time_s as in trace.csv and each of "particles" and "path" present only when it
// changed since the last line that has it (rounded to whole mm and degrees, as the live viewer
// sends them); a reader holds each from its line's cycle until the next line that has it. The path
// is written at every change (it changes when a plan is made or dropped). The particles move at
// every filter update (each 50 mm or 5 degrees driven): they are written at most every
// kNavParticlesEveryS of trial time, and at the last cycle. On lab.map, seed 3 (1009 cycles, 100 s)
// the sample changed at 277 cycles, 876 KB written at each change; once a second it is 97 lines,
// 299 KB, against trace.csv's 118 KB.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "speedy/engine/trial.hpp"

namespace speedy::engine {

// The header's columns, in order. Poses in mm and degrees; NaN where unknown (no truth, no
// estimate); events joined by ';'.
extern const std::vector<std::string> kTraceCsvColumns;

inline constexpr const char* kNavJsonlName = "nav.jsonl";
inline constexpr double kNavParticlesEveryS = 1.0;

// The particles as [[x_mm, y_mm, heading_deg], ...] and the path as [[x_mm, y_mm], ...], rounded to
// whole mm and degrees: the form of the viewer's cycles and of nav.jsonl.
nlohmann::json particlesJson(const std::vector<robot::Pose2D>& particles);
nlohmann::json pathJson(const std::vector<world::Point2>& path);

// Writes `result.trace` to `path`, and nav.jsonl in its folder when a row has particles or a path
// (else removes a nav.jsonl left there by an earlier trial). Throws std::runtime_error naming the
// file when it cannot.
void writeTraceCsv(const std::filesystem::path& path, const TrialResult& result);

}  // namespace speedy::engine
