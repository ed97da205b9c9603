#pragma once
// Repeated rollouts of one controller on one scenario, as `gainsched evaluate` (and the Python
// package's Experiment.evaluate) report them: rollout r has the noise of seed
// derive_seed(seed, {r}).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gainsched/engine/loop/closed_loop.hpp"

namespace gs {

struct Rollouts {
  std::vector<double> rewards;  ///< -(total cost) of each rollout
  double mean = 0.0;
  double stddev = 0.0;  ///< the sample standard deviation; 0 for one rollout
  double min = 0.0;
  double max = 0.0;
  /// violations[r]: rollout r's, one per Scenario::constraints entry (violations_to_json).
  std::vector<std::vector<ViolationSummary>> violations;
  /// With an estimator: its errors over every rollout, in rollout order.
  EstimationErrors estimation;
};

/// Runs `reps` (at least 1) rollouts, recording the first into `first` when given.
Rollouts run_rollouts(ClosedLoop& loop, const Scenario& scenario, std::uint64_t seed,
                      std::size_t reps, bool noise, Trajectory* first = nullptr);

}  // namespace gs
