#pragma once
// `--plot` of simulate and evaluate: the figures `run` draws, for the rollout the command wrote.

#include <filesystem>
#include <string>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/trajectory.hpp"

namespace gs::cli {

/// Draws `rollout` into `out`/plots/ (study/plots.hpp) and prints the figures written. Returns
/// the exit status: 0, or 1 after saying on stderr why no figure (or not every figure) was drawn,
/// gnuplot missing included.
int draw_rollout_plots(const char* command, const Experiment& experiment,
                       const std::string& controller, const std::string& scenario,
                       const Trajectory& rollout, const std::filesystem::path& out);

}  // namespace gs::cli
