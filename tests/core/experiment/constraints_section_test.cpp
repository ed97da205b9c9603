// `loop.constraints` and the scenarios' and sub-episodes' overrides (loop_constraints.cpp):
// what a file declares ends up in LoopSettings::constraints and each sub-episode with its
// indices resolved, every refusal has its exact message, and the warnings of limits a scenario
// starts outside of.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "experiment_error.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using gs::testing::error_of;

// plants/first_order: state x, input u in [-10, 10]; pid has no signal named like a variable.
std::string experiment(const std::string& constraints, const std::string& scenarios = "") {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
loop:
  dt: 0.1
  controlled: [x]
  constraints: )" +
         constraints + "\n" +
         (scenarios.empty() ? "scenarios: {step: {steps: 10, setpoints: {x: 1}}}\n" : scenarios) +
         R"(controllers:
  hold: {plugin: open_loop, settings: {inputs: {u: [1.5]}}}
)";
}

TEST(ConstraintsSection, ResolvesStatesAndInputsWithTheirLimits) {
  const auto e = Experiment::parse(
      experiment("{x: {max: 2.5, type: soft}, u: {min: -1, max: 4, max_rate: 0.5}}"), "c.yaml");
  const auto& c = e->loop().constraints;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].name, "x");
  EXPECT_EQ(c[0].kind, ConstrainedKind::state);
  EXPECT_EQ(c[0].index, 0u);
  EXPECT_FALSE(c[0].min.has_value());
  EXPECT_EQ(c[0].max, 2.5);
  EXPECT_FALSE(c[0].hard);
  EXPECT_EQ(c[1].kind, ConstrainedKind::input);
  EXPECT_EQ(c[1].min, -1.0);
  EXPECT_EQ(c[1].max, 4.0);
  EXPECT_EQ(c[1].max_rate, 0.5);
  EXPECT_TRUE(c[1].hard);
  const Scenario& step = e->scenario("step");
  ASSERT_EQ(step.constraints.size(), 2u);
  ASSERT_EQ(step.sub_episodes[0].constraints.size(), 2u);
  EXPECT_EQ(step.sub_episodes[0].constraints[1].max_rate, 0.5);
  EXPECT_TRUE(e->warnings().empty());
}

TEST(ConstraintsSection, NoneDeclaredIsEmptyEverywhere) {
  const auto e = Experiment::parse(experiment("{}"), "c.yaml");
  EXPECT_TRUE(e->loop().constraints.empty());
  EXPECT_TRUE(e->scenario("step").constraints.empty());
  EXPECT_TRUE(e->scenario("step").sub_episodes[0].constraints.empty());
}

TEST(ConstraintsSection, ASubEpisodeTightensALimitAndAddsOne) {
  const auto e = Experiment::parse(experiment("{x: {min: -1, max: 2.5}}", R"(scenarios:
  phases:
    setpoints: {x: 1}
    sub_episodes:
      - {steps: 5}
      - {steps: 5, constraints: {x: {max: 2.0}, u: {max_rate: 0.25}}}
)"),
                                   "c.yaml");
  const Scenario& s = e->scenario("phases");
  ASSERT_EQ(s.constraints.size(), 2u);
  EXPECT_EQ(s.constraints[0].name, "x");
  EXPECT_EQ(s.constraints[0].max, 2.5);  // the first sub-episode's
  EXPECT_EQ(s.constraints[1].name, "u");
  EXPECT_EQ(s.constraints[1].max_rate, 0.25);
  const auto& first = s.sub_episodes[0].constraints;
  const auto& second = s.sub_episodes[1].constraints;
  ASSERT_EQ(first.size(), 2u);
  ASSERT_EQ(second.size(), 2u);
  EXPECT_EQ(first[0].max, 2.5);
  EXPECT_FALSE(first[1].limits_level() || first[1].limits_rate());  // u unlimited here
  EXPECT_EQ(second[0].min, -1.0);                                   // kept from the loop's
  EXPECT_EQ(second[0].max, 2.0);                                    // tightened
  EXPECT_EQ(second[1].max_rate, 0.25);
  // The loop's own list is untouched: what an nmpc plans within.
  ASSERT_EQ(e->loop().constraints.size(), 1u);
  EXPECT_EQ(e->loop().constraints[0].max, 2.5);
}

TEST(ConstraintsSection, AScenarioOverrideAppliesToAllItsSubEpisodes) {
  const auto e = Experiment::parse(experiment("{x: {max: 2.5}}", R"(scenarios:
  tight: {steps: 4, setpoints: {x: 1}, constraints: {x: {max: 1.5, type: soft}}}
)"),
                                   "c.yaml");
  const Scenario& s = e->scenario("tight");
  ASSERT_EQ(s.sub_episodes[0].constraints.size(), 1u);
  EXPECT_EQ(s.sub_episodes[0].constraints[0].max, 1.5);
  EXPECT_FALSE(s.sub_episodes[0].constraints[0].hard);
}

TEST(ConstraintsSection, RefusalsNameTheLocationTheVariableAndTheValue) {
  EXPECT_EQ(error_of(experiment("{xx: {max: 1}}")),
            "bad.yaml:6:21: loop.constraints.xx: no state, input or controller signal is named "
            "'xx'; did you mean 'x'? (states: x; inputs: u; signals: none)");
  EXPECT_EQ(error_of(experiment("{x: {min: 3, max: 2}}")),
            "bad.yaml:6:20: loop.constraints.x: constraint on state 'x': min 3 is greater than "
            "max 2");
  EXPECT_EQ(error_of(experiment("{x: {max_rate: 0.5}}")),
            "bad.yaml:6:20: loop.constraints.x: constraint on state 'x': max_rate 0.5 is only for "
            "inputs (the largest move per control interval)");
  EXPECT_EQ(error_of(experiment("{u: {max_rate: -0.5}}")),
            "bad.yaml:6:20: loop.constraints.u: constraint on input 'u': max_rate -0.5 is "
            "negative");
  EXPECT_EQ(error_of(experiment("{u: {type: soft}}")),
            "bad.yaml:6:20: loop.constraints.u: constraint on input 'u': no min, max or "
            "max_rate: a constraint needs a limit");
  EXPECT_EQ(error_of(experiment("{x: {max: .inf}}")),
            "bad.yaml:6:26: loop.constraints.x.max: expected a finite number, found '.inf'");
  EXPECT_EQ(
      error_of(experiment("{x: {maximum: 1}}")),
      "bad.yaml:6:21: loop.constraints.x.maximum: unknown key 'maximum' (valid keys: min, max, "
      "max_rate, type)");
  EXPECT_EQ(error_of(experiment("{x: {max: 1, type: firm}}")),
            "bad.yaml:6:35: loop.constraints.x.type: expected one of hard, soft, found 'firm'");
  EXPECT_EQ(error_of(experiment("[x]")),
            "bad.yaml:6:16: loop.constraints: expected a mapping from plant variables to limits "
            "{min, max, max_rate, type}, found a sequence");
  // In a sub-episode, located there.
  EXPECT_EQ(error_of(experiment("{}", R"(scenarios:
  s: {setpoints: {x: 1}, sub_episodes: [{steps: 2, constraints: {x: {min: 1, max: 0}}}]}
)")),
            "bad.yaml:8:69: scenarios.s.sub_episodes[0].constraints.x: constraint on state 'x': "
            "min 1 is greater than max 0");
}

TEST(ConstraintsSection, WarnsOfAStartOrASetpointOutsideALimit) {
  const auto e = Experiment::parse(experiment("{x: {min: 0.5, max: 2.5}}", R"(scenarios:
  high: {steps: 4, setpoints: {x: 3}}
)"),
                                   "c.yaml");
  ASSERT_EQ(e->warnings().size(), 2u);
  EXPECT_EQ(e->warnings()[0],
            "c.yaml:8:9: scenario 'high': the initial value of state 'x' is 0, outside its "
            "constraint (margin -0.5)");
  EXPECT_EQ(e->warnings()[1],
            "c.yaml:8:9: scenario 'high': the setpoint 3 of state 'x' is outside its constraint "
            "(margin -0.5): tracking it violates the limit");
}

}  // namespace
}  // namespace gs
