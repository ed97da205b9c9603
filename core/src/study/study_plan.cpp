#include <algorithm>

#include <fmt/format.h>

#include "drawn_plant_bounds.hpp"
#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"

namespace gs {

StudyPlan parse_study_plan(const ConfigNode& node, const Experiment& experiment) {
  node.allow_only({"description", "controllers", "test_scenarios", "seeds", "reps", "noise", "seed",
                   "optimal_bound"});
  StudyPlan plan;
  if (auto controllers = node.find("controllers")) {
    plan.controllers = controllers->as_distinct_strings();
    if (plan.controllers.empty())
      controllers->fail("expected at least one controller");
    for (std::size_t i = 0; i < plan.controllers.size(); ++i) {
      try {
        experiment.controller_spec(plan.controllers[i]);
      } catch (const ConfigError& e) {
        controllers->at(i).fail(e.what());
      }
    }
  } else {
    for (const auto& spec : experiment.controllers())
      plan.controllers.push_back(spec.name);
  }
  const ConfigNode scenarios = node["test_scenarios"];
  plan.test_scenarios = scenarios.as_distinct_strings();
  if (plan.test_scenarios.empty())
    scenarios.fail("expected at least one test scenario");
  for (std::size_t i = 0; i < plan.test_scenarios.size(); ++i) {
    try {
      experiment.scenario(plan.test_scenarios[i]);
    } catch (const ConfigError& e) {
      scenarios.at(i).fail(e.what());
    }
  }
  if (auto seeds = node.find("seeds")) {
    plan.seeds = seeds->as_size();
    if (plan.seeds == 0)
      seeds->fail("expected at least 1 seed, found 0");
    if (plan.seeds > limits::seeds) {
      seeds->fail(fmt::format("{} seeds is more than the limit of {} (limits::seeds)", plan.seeds,
                              limits::seeds));
    }
  }
  if (auto reps = node.find("reps")) {
    plan.reps = reps->as_size();
    if (plan.reps == 0)
      reps->fail("expected at least 1 rep, found 0");
    if (plan.reps > limits::reps) {
      reps->fail(fmt::format("{} reps is more than the limit of {} (limits::reps)", plan.reps,
                             limits::reps));
    }
  }
  plan.noise = node.get_bool("noise", true);
  plan.optimal_bound = node.get_bool("optimal_bound", false);
  if (plan.optimal_bound) {
    try {
      for (const auto& name : plan.test_scenarios) {
        // A scenario that draws its plant has a bound per drawn plant: the problem of one.
        const Scenario& scenario = experiment.scenario(name);
        check_optimal_bound_problem(experiment,
                                    scenario.sampled_parameters.empty()
                                        ? scenario
                                        : detail::drawn_plant_scenario(experiment, scenario, 0));
      }
    } catch (const ConfigError& e) {
      node["optimal_bound"].fail(e.what());
    }
  }
  if (auto seed = node.find("seed"))
    plan.seed = seed->as_uint64();
  check_study_limits(plan, fmt::format("{}: {}", node.location(), node.path()));
  return plan;
}

void check_reps(std::size_t reps, const std::string& origin) {
  if (reps == 0)
    throw ConfigError(fmt::format("{}: expected at least 1 rep, found 0", origin));
  if (reps > limits::reps) {
    throw ConfigError(fmt::format("{}: {} reps is more than the limit of {} (limits::reps)", origin,
                                  reps, limits::reps));
  }
}

void check_study_limits(const StudyPlan& plan, const std::string& origin) {
  if (plan.seeds == 0)
    throw ConfigError(fmt::format("{}: expected at least 1 seed, found 0", origin));
  if (plan.seeds > limits::seeds) {
    throw ConfigError(fmt::format("{}: {} seeds is more than the limit of {} (limits::seeds)",
                                  origin, plan.seeds, limits::seeds));
  }
  check_reps(plan.reps, origin);
  // Each factor is at most 10^4 here, so the product fits in 64 bits.
  const std::uint64_t rollouts =
      std::uint64_t{plan.controllers.size()} * plan.seeds * plan.test_scenarios.size() * plan.reps;
  if (rollouts > limits::study_rollouts) {
    throw ConfigError(fmt::format(
        "{}: {} controller(s) x {} seed(s) x {} test scenario(s) x {} rep(s) = {} test rollouts, "
        "more than the limit of {} (limits::study_rollouts)",
        origin, plan.controllers.size(), plan.seeds, plan.test_scenarios.size(), plan.reps,
        rollouts, limits::study_rollouts));
  }
}

nlohmann::json to_json(const StudyPlan& plan) {
  return {{"controllers", plan.controllers},
          {"test_scenarios", plan.test_scenarios},
          {"seeds", plan.seeds},
          {"reps", plan.reps},
          {"noise", plan.noise},
          {"evaluation_seed", plan.seed},
          {"budget", plan.budget},
          {"optimal_bound", plan.optimal_bound}};
}

}  // namespace gs
