#pragma once
// `gainsched analyze steady-state|rga EXPERIMENT.yaml [--out DIR] [--force]`: the plant's
// steady states over a grid of inputs, or its gain matrix and relative gain array, as the
// experiment's `analysis:` section says (see gainsched/engine/analysis/steady_state.hpp).
// `gainsched analyze optimal EXPERIMENT.yaml --scenario S`: the scenario's optimal bound
// (optimal_command.cpp). `gainsched analyze operating-points`: design_command.hpp.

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
};

/// `analyze optimal` (optimal_command.cpp).
int analyze_optimal(const AnalyzeOptions& options);

}  // namespace gs::cli
