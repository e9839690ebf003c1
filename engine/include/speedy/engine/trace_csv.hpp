#pragma once
// A trial's trace as CSV (trace.csv of `speedy dock --out` and `speedy batch --keep-traces`): one
// row per controller cycle, the columns of kTraceCsvColumns. `speedy view --replay` reads it back
// by column name.

#include <filesystem>
#include <string>
#include <vector>

#include "speedy/engine/trial.hpp"

namespace speedy::engine {

// The header's columns, in order. Poses in mm and degrees; NaN where unknown (no truth, no
// estimate); events joined by ';'.
extern const std::vector<std::string> kTraceCsvColumns;

// Writes `result.trace` to `path`. Throws std::runtime_error naming the file when it cannot.
void writeTraceCsv(const std::filesystem::path& path, const TrialResult& result);

}  // namespace speedy::engine
