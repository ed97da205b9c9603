#include "drawn_plant_bounds.hpp"

#include <cmath>

#include <fmt/format.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/parameter_sampling.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"
#include "gainsched/error.hpp"
#include "gainsched/random.hpp"

namespace gs::detail {

Scenario drawn_plant_scenario(const Experiment& experiment, const Scenario& scenario,
                              std::uint64_t seed) {
  std::vector<double> drawn(scenario.sampled_parameters.size());
  draw_parameters(scenario.sampled_parameters, seed, drawn);
  // As ClosedLoop::use_plant_parameters: a sub-episode without values of its own runs the
  // loop's (plant.parameters over the plant's defaults, always filled by the plant section).
  Scenario fixed = scenario;
  for (SubEpisode& sub : fixed.sub_episodes) {
    if (sub.parameters.empty())
      sub.parameters = experiment.loop().parameters;
    for (std::size_t i = 0; i < drawn.size(); ++i)
      sub.parameters[scenario.sampled_parameters[i].index] = drawn[i];
  }
  fixed.sampled_parameters.clear();
  return fixed;
}

std::vector<double> optimal_bound_rewards_per_draw(const Experiment& experiment,
                                                   const Scenario& scenario, const StudyPlan& plan,
                                                   const StudyLog& log) {
  std::vector<double> rewards;
  for (std::size_t rep = 0; rep < plan.reps; ++rep) {
    const Scenario drawn =
        drawn_plant_scenario(experiment, scenario, derive_seed(plan.seed, {rep}));
    try {
      rewards.push_back(-optimal_bound(experiment, drawn).cost.total_cost);
    } catch (const ConfigError&) {
      throw;  // the problem itself (its size, the plant): the same for every draw
    } catch (const Error& e) {
      rewards.push_back(std::nan(""));
      log(fmt::format("optimal bound on {}, plant of rollout {}: not solved: {}", scenario.name,
                      rep, e.what()));
    }
  }
  return rewards;
}

}  // namespace gs::detail
