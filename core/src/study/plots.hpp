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

/// The figures write_plots() draws for a study, for one rollout (`simulate --plot`,
/// `evaluate --plot`): the tracking plot of `controller` on `scenario` and, when the controller
/// scheduled its gains, the gains plot, in `out`/plots/. Returns the files written; when gnuplot
/// is missing or fails, returns what it drew before and says why in `problem`.
std::vector<std::filesystem::path> write_rollout_plots(
    const Experiment& experiment, const std::string& controller, const std::string& scenario,
    const Trajectory& rollout, const std::filesystem::path& out, std::string& problem);

}  // namespace gs::detail
