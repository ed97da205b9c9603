#pragma once
// Figures of a study, drawn by gnuplot (Debian's gnuplot-nox) from CSV files it can read.

#include <filesystem>
#include <string>
#include <vector>

#include "gainsched/engine/study/study.hpp"

namespace gs {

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

/// Runs gnuplot on `script`, kept as `script_file`, and puts each of `figures` in place
/// whole: gnuplot runs a copy of the script in which each figure's quoted name is replaced by
/// its temporary_sibling() (atomic_file.hpp), and the figures are renamed only once gnuplot has
/// succeeded (removed if it fails). gnuplot's output goes
/// to `script_file`.log, kept when `keep_log` or on failure. Returns false, saying why in
/// `problem`, when gnuplot fails.
bool run_gnuplot(const std::filesystem::path& script_file, const std::string& script,
                 const std::vector<std::filesystem::path>& figures, bool keep_log,
                 std::string& problem);

}  // namespace gs
