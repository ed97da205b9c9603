#pragma once
// The files of an optimal bound (optimal_bound.hpp) as `gainsched analyze optimal` writes them:
// inputs.csv (the optimal inputs), trajectory.csv (their replay, simulate's columns) and
// summary.json (the cost and every sub-episode's solve). Here rather than in the command so that
// the CLI and Python report the same numbers and write the same bytes.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "gainsched/engine/optimal_control/optimal_bound.hpp"

namespace gs {

class Experiment;

/// inputs.csv: sub_episode, step and every input of the plant, one row per control step.
std::string optimal_inputs_csv(const Plant& plant, const InputSequence& inputs);

/// summary.json's document: the experiment (and its file, made absolute), the scenario, the
/// total and per-sub-episode cost of the replay with its reward, every solve's status and
/// measures, and the wall time the bound took.
nlohmann::json optimal_bound_summary(const Experiment& experiment,
                                     const std::filesystem::path& experiment_file,
                                     const std::string& scenario, const OptimalBound& bound,
                                     double wall_seconds);

/// Writes inputs.csv, trajectory.csv and summary.json (`summary`, two-space indented) into `out`.
void write_optimal_bound(const Experiment& experiment, const OptimalBound& bound,
                         const nlohmann::json& summary, const std::filesystem::path& out);

}  // namespace gs
