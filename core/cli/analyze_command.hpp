#pragma once
// `gainsched analyze steady-state|rga EXPERIMENT.yaml [--out DIR] [--force]`: the plant's
// steady states over a grid of inputs, or its gain matrix and relative gain array, as the
// experiment's `analysis:` section says (see gainsched/steady_state.hpp).

#include <string>

namespace gs::cli {

struct AnalyzeOptions {
  std::string what;        // "steady-state" or "rga"
  std::string experiment;  // the experiment file
  std::string out;         // empty: results/<experiment>/analyze-<what>
  bool force = false;
};

int analyze(const AnalyzeOptions& options);

}  // namespace gs::cli
