// `run.optimal_bound` over a scenario that draws its plant (drawn_plant_bounds.cpp): rollout r's
// bound is the bound of the plant rollout r drew. Checked end to end against the bound of an
// experiment whose scenario is given those values (printed with 17 digits, so the same doubles):
// bitwise the same, on the first-order lag of examples/first_order/uncertainty.yaml.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <string>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

std::string experiment_text(const std::string& drawn_parameters) {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
integrator: {method: dopri5, rtol: 1.0e-10, atol: 1.0e-10}
loop: {dt: 0.1, controlled: [x], cost: {setpoint_error: {x: 1.0}, input_change: {u: 0.01}}}
scenarios:
  drawn:
    steps: 20
    setpoints: {x: 1.0}
    parameters: )" +
         drawn_parameters +
         R"(
controllers:
  pi:
    plugin: pid
    settings: {loops: [{measured: x, input: u, kp: 1.0, tau_i: 0.5, tau_d: 0.0}]}
)";
}

TEST(DrawnPlantBounds, EachRolloutsBoundIsTheBoundOfThePlantItDrew) {
  const auto experiment = Experiment::parse(
      experiment_text("{tau: {relative: 0.2}, K: {uniform: {low: 1.6, high: 2.4}}}"), "d.yaml");
  StudyPlan plan;
  plan.controllers = {"pi"};
  plan.test_scenarios = {"drawn"};
  plan.reps = 3;
  plan.seed = 7;
  plan.noise = false;
  plan.optimal_bound = true;
  const StudyResult result = run_study(*experiment, plan, 2, [](const std::string&) {});
  ASSERT_EQ(result.optimal_bound_draws.size(), 1u);
  const std::vector<double>& bounds = result.optimal_bound_draws[0];
  ASSERT_EQ(bounds.size(), 3u);
  const StudyEvaluation& evaluation = result.evaluations.at(0);
  ASSERT_EQ(evaluation.drawn_parameters.size(), 3u);
  for (std::size_t rep = 0; rep < 3; ++rep) {
    const std::vector<double>& drawn = evaluation.drawn_parameters[rep];
    ASSERT_EQ(drawn.size(), 2u);  // in the file's order: tau, K
    const auto fixed = Experiment::parse(
        experiment_text(fmt::format("{{tau: {:.17g}, K: {:.17g}}}", drawn[0], drawn[1])),
        "fixed.yaml");
    const double bound = -optimal_bound(*fixed, fixed->scenario("drawn")).cost.total_cost;
    EXPECT_EQ(bounds[rep], bound) << "rollout " << rep;  // bitwise
    // A bound is the best any controller can do on that plant.
    EXPECT_GE(bounds[rep], evaluation.rewards[rep]) << "rollout " << rep;
  }
  EXPECT_NE(bounds[0], bounds[1]);  // three plants, three bounds
  EXPECT_NE(bounds[1], bounds[2]);
}

// `analyze optimal` bounds one plant: a scenario that draws its plant is refused, and told where
// each drawn plant's bound is.
TEST(DrawnPlantBounds, OneBoundOfASampledScenarioIsRefused) {
  const auto experiment =
      Experiment::parse(experiment_text("{tau: {relative: 0.2}, K: 1.8}"), "d.yaml");
  try {
    check_optimal_bound_problem(*experiment, experiment->scenario("drawn"));
    FAIL() << "a sampled scenario was accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "scenario 'drawn' draws its plant per rollout (parameters tau): the optimal "
                 "bound is that of one plant, so give the scenario's parameters values, or bound "
                 "each drawn plant with `run: {optimal_bound: true}` (docs/uncertainty.md)");
  }
}

}  // namespace
}  // namespace gs
