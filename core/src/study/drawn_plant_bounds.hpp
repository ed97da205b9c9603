#pragma once
// The optimal bound of a sampled scenario (`run.optimal_bound` over the draws): a bound is that
// of one plant, so each drawn plant gets its own, and a controller's gap is taken rollout by
// rollout against the bound of the plant that rollout drew. A gap to one nominal bound would mix
// the controller's shortfall with how much harder or easier each drawn plant is.

#include <cstdint>
#include <vector>

#include "gainsched/engine/study/study.hpp"
#include "gainsched/scenario.hpp"

namespace gs::detail {

/// `scenario` with the plant rollout seed `seed` draws fixed in every sub-episode (as
/// ClosedLoop::run draws it: parameter_sampling.hpp) and nothing left to draw.
Scenario drawn_plant_scenario(const Experiment& experiment, const Scenario& scenario,
                              std::uint64_t seed);

/// The optimal bound's reward (minus its total cost) of the plant each evaluation rollout
/// rep = 0 .. plan.reps - 1 draws on `scenario` (the same for every policy: its seed is
/// derive_seed(plan.seed, {rep})); NaN where the bound's problem was not solved (logged).
std::vector<double> optimal_bound_rewards_per_draw(const Experiment& experiment,
                                                   const Scenario& scenario, const StudyPlan& plan,
                                                   const StudyLog& log);

}  // namespace gs::detail
