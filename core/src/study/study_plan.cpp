#include <algorithm>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/experiment.hpp"
#include "gainsched/study.hpp"

namespace gs {

StudyPlan parse_study_plan(const ConfigNode& node, const Experiment& experiment) {
  node.allow_only(
      {"description", "controllers", "test_scenarios", "seeds", "reps", "noise", "seed"});
  StudyPlan plan;
  if (auto controllers = node.find("controllers")) {
    plan.controllers = controllers->as_strings();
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
  plan.test_scenarios = scenarios.as_strings();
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
  }
  if (auto reps = node.find("reps")) {
    plan.reps = reps->as_size();
    if (plan.reps == 0)
      reps->fail("expected at least 1 rep, found 0");
  }
  plan.noise = node.get_bool("noise", true);
  if (auto seed = node.find("seed"))
    plan.seed = seed->as_uint64();
  return plan;
}

nlohmann::json to_json(const StudyPlan& plan) {
  return {{"controllers", plan.controllers},
          {"test_scenarios", plan.test_scenarios},
          {"seeds", plan.seeds},
          {"reps", plan.reps},
          {"noise", plan.noise},
          {"evaluation_seed", plan.seed},
          {"budget", plan.budget}};
}

}  // namespace gs
