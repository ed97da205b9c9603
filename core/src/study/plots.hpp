#pragma once
// Figures of a study, drawn by gnuplot (Debian's gnuplot-nox) from CSV files it can read.

#include <filesystem>
#include <string>
#include <vector>

#include "gainsched/study.hpp"

namespace gs::detail {

/// Writes plots/ (PNG and SVG) into `out`: setpoint tracking per test scenario, PID gains of
/// controllers that schedule them, learning curves. Returns the files written; when gnuplot is
/// missing or fails, returns none and says why in `problem`.
std::vector<std::filesystem::path> write_plots(const Experiment& experiment,
                                               const StudyResult& result,
                                               const std::filesystem::path& out,
                                               std::string& problem);

}  // namespace gs::detail
