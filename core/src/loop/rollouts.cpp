#include "gainsched/engine/loop/rollouts.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gainsched/random.hpp"

namespace gs {

Rollouts run_rollouts(ClosedLoop& loop, const Scenario& scenario, std::uint64_t seed,
                      std::size_t reps, bool noise, Trajectory* first) {
  Rollouts out;
  for (std::size_t rep = 0; rep < reps; ++rep) {
    const EpisodeResult result =
        loop.run(scenario, derive_seed(seed, {rep}), noise, rep == 0 ? first : nullptr);
    out.rewards.push_back(-result.total_cost);
    out.violations.push_back(result.violations);
    if (result.estimation.size() > 0)
      out.estimation.merge(result.estimation);
  }
  const auto& rewards = out.rewards;
  out.mean = std::accumulate(rewards.begin(), rewards.end(), 0.0) / rewards.size();
  double variance = 0.0;
  for (double r : rewards)
    variance += (r - out.mean) * (r - out.mean);
  out.stddev = rewards.size() > 1 ? std::sqrt(variance / (rewards.size() - 1)) : 0.0;
  const auto [low, high] = std::minmax_element(rewards.begin(), rewards.end());
  out.min = *low;
  out.max = *high;
  return out;
}

}  // namespace gs
