// A study over a scenario that draws its plant (docs/uncertainty.md): the same evaluation seed
// gives the same draws, and so the same rewards, on 1 and 2 threads and whatever the order of the
// test scenarios (the distributed run is in tests/core/distributed).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/study/study.hpp"

namespace gs {
namespace {

std::unique_ptr<Experiment> experiment() {
  return Experiment::parse(std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
loop: {dt: 0.1, controlled: [x], cost: {setpoint_error: {x: 1}, input_change: {u: 0.01}}}
scenarios:
  nominal: {steps: 10, setpoints: {x: 1}}
  drawn:
    steps: 10
    setpoints: {x: 1}
    parameters: {tau: {relative: 0.2}, K: {uniform: {low: 1.6, high: 2.4}}}
controllers:
  pi: {plugin: pid, settings: {loops: [{measured: x, input: u, kp: 1, tau_i: 0.5, tau_d: 0}]}}
)",
                           "drawn.yaml");
}

const StudyEvaluation& drawn_of(const StudyResult& result) {
  for (const auto& e : result.evaluations) {
    if (e.scenario == "drawn")
      return e;
  }
  ADD_FAILURE() << "no evaluation of 'drawn'";
  return result.evaluations.at(0);
}

TEST(SampledStudy, SameDrawsOnOneAndTwoThreadsAndInAnyScenarioOrder) {
  const auto e = experiment();
  StudyPlan plan;
  plan.controllers = {"pi"};
  plan.reps = 4;
  plan.noise = false;
  plan.seed = 7;
  plan.test_scenarios = {"drawn", "nominal"};
  const StudyResult one = run_study(*e, plan, 1, [](const std::string&) {});
  const StudyResult two = run_study(*e, plan, 2, [](const std::string&) {});
  plan.test_scenarios = {"nominal", "drawn"};
  const StudyResult reordered = run_study(*e, plan, 2, [](const std::string&) {});
  const StudyEvaluation& reference = drawn_of(one);
  ASSERT_EQ(reference.drawn_parameters.size(), 4u);
  ASSERT_EQ(reference.drawn_parameters[0].size(), 2u);
  // Four different plants, each of them on the same rollout in every run.
  EXPECT_NE(reference.drawn_parameters[0], reference.drawn_parameters[1]);
  EXPECT_NE(reference.rewards[0], reference.rewards[1]);
  for (const StudyResult* other : {&two, &reordered}) {
    EXPECT_EQ(drawn_of(*other).drawn_parameters, reference.drawn_parameters);
    EXPECT_EQ(drawn_of(*other).rewards, reference.rewards);
  }
}

}  // namespace
}  // namespace gs
