#pragma once
// `gainsched analyze steady-state|rga EXPERIMENT.yaml [--out DIR] [--force]`: the plant's
// steady states over a grid of inputs, or its gain matrix and relative gain array, as the
// experiment's `analysis:` section says (see gainsched/engine/analysis/steady_state.hpp).
// `gainsched analyze optimal EXPERIMENT.yaml --scenario S`: the scenario's optimal bound
// (optimal_command.cpp). `gainsched analyze operating-points`: design_command.hpp.
// `gainsched analyze estimate EXPERIMENT.yaml --trajectory FILE`: an estimator replayed on a
// recorded trajectory (estimate_command.cpp).

#include <cstdint>
#include <string>
#include <vector>

namespace gs::cli {

struct AnalyzeOptions {
  std::string what;        // "steady-state", "rga", "operating-points" or "optimal"
  std::string experiment;  // the experiment file
  std::string out;         // empty: results/<experiment>/analyze-<what>
  bool force = false;
  std::string scenario;           // optimal: empty for the simulate section's
  std::string integrator;         // optimal: the model's integrator, "" or "auto" for the rule's
  std::vector<std::string> hold;  // optimal: NAME=VALUE, inputs held at a value throughout
  std::string starts = "steady_states";  // optimal: Ipopt's starts, constant or steady_states
  std::string trajectory;                // estimate: the recorded trajectory.csv
  std::string estimator = "ekf";         // estimate: the estimator plugin
  std::string settings;                  // estimate: a YAML file of the estimator's settings
  std::vector<std::string> measure;      // estimate: the measured states (default: every state)
  std::vector<double> sensor_noise;      // estimate: their sensor noise std (default: loop noise)
  std::uint64_t seed = 1;                // estimate: the sensor noise's seed
};

/// `analyze optimal` (optimal_command.cpp).
int analyze_optimal(const AnalyzeOptions& options);
/// `analyze estimate` (estimate_command.cpp).
int analyze_estimate(const AnalyzeOptions& options);

}  // namespace gs::cli
