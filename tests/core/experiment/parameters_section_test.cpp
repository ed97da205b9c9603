// `parameters:` in scenarios and sub-episodes (scenario_parameters.cpp): fixed values layer
// loop < scenario < sub-episode into SubEpisode::parameters, distributions become
// Scenario::sampled_parameters truncated to the declared range, and each refusal has its exact
// message.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "experiment_error.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using gs::testing::error_of;

// plants/first_order: parameters K and tau (both unbounded: tau < 0 is an unstable lag), default
// 1 and 0.5.
std::string experiment(const std::string& scenario_parameters,
                       const std::string& plant_parameters = "{}",
                       const std::string& sub_parameters = "") {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: )" +
         plant_parameters + R"(}
loop: {dt: 0.1, controlled: [x]}
scenarios:
  varied:
    steps: 5
    setpoints: {x: 1}
    parameters: )" +
         scenario_parameters + "\n" +
         (sub_parameters.empty()
              ? ""
              : "    sub_episodes:\n      - {}\n      - {parameters: " + sub_parameters + "}\n") +
         R"(  plain: {steps: 5, setpoints: {x: 1}}
controllers:
  pid: {plugin: pid, settings: {loops: [{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0}]}}
)";
}

TEST(ParametersSection, ValuesLayerLoopScenarioSubEpisode) {
  const auto e = Experiment::parse(experiment("{K: 2}", "{tau: 0.7}", "{tau: 0.9}"), "p.yaml");
  EXPECT_EQ(e->loop().parameters, (std::vector<double>{1.0, 0.7}));
  const Scenario& varied = e->scenario("varied");
  ASSERT_EQ(varied.sub_episodes.size(), 2u);
  EXPECT_EQ(varied.sub_episodes[0].parameters, (std::vector<double>{2.0, 0.7}));
  EXPECT_EQ(varied.sub_episodes[1].parameters, (std::vector<double>{2.0, 0.9}));
  EXPECT_TRUE(varied.sampled_parameters.empty());
  // Another scenario keeps the loop's (the nominal model's) parameters.
  EXPECT_TRUE(e->scenario("plain").sub_episodes[0].parameters.empty());
}

TEST(ParametersSection, DistributionsAreTruncatedToTheDeclaredRange) {
  const auto e = Experiment::parse(
      experiment("{K: {uniform: {low: 0.5, high: 1.5}}, tau: {relative: 0.1}}", "{tau: 0.8}"),
      "p.yaml");
  const auto& sampled = e->scenario("varied").sampled_parameters;
  ASSERT_EQ(sampled.size(), 2u);
  EXPECT_EQ(sampled[0].name, "K");
  EXPECT_EQ(sampled[0].index, 0u);
  EXPECT_EQ(sampled[0].kind, ParameterDistributionKind::uniform);
  EXPECT_EQ(sampled[0].low, 0.5);
  EXPECT_EQ(sampled[0].high, 1.5);
  EXPECT_EQ(sampled[1].name, "tau");
  EXPECT_EQ(sampled[1].index, 1u);
  EXPECT_EQ(sampled[1].kind, ParameterDistributionKind::normal);
  EXPECT_EQ(sampled[1].mean, 0.8);
  EXPECT_EQ(sampled[1].std_dev, 0.1 * 0.8);
  EXPECT_EQ(sampled[1].low, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(sampled[1].high, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(e->scenario("varied").sub_episodes[0].parameters.empty());

  const auto n = Experiment::parse(
      experiment("{tau: {normal: {mean: 0.5, std: 0.1, high: 0.6}}, K: {lognormal: {mu: 0, "
                 "sigma: 0.2}}}"),
      "p.yaml");
  const auto& drawn = n->scenario("varied").sampled_parameters;
  ASSERT_EQ(drawn.size(), 2u);
  EXPECT_EQ(drawn[0].name, "tau");
  EXPECT_EQ(drawn[0].low, -std::numeric_limits<double>::infinity());  // tau has no range
  EXPECT_EQ(drawn[0].high, 0.6);
  EXPECT_EQ(drawn[1].kind, ParameterDistributionKind::lognormal);
  EXPECT_EQ(drawn[1].std_dev, 0.2);
}

TEST(ParametersSection, BadParametersAreRefusedWithTheirLocation) {
  EXPECT_EQ(error_of(experiment("{taux: 1}")),
            "bad.yaml:8:24: scenarios.varied.parameters.taux: the plant has no parameter named "
            "'taux'; did you mean 'tau'? (parameters: K, tau)");
  EXPECT_EQ(
      error_of(experiment("{tau: .inf}")),
      "bad.yaml:8:23: scenarios.varied.parameters.tau: expected a finite number, found '.inf'");
  EXPECT_EQ(error_of(experiment("{K: {normal: {mean: 1, std: -0.1}}}")),
            "bad.yaml:8:45: scenarios.varied.parameters.K.normal.std: expected a finite, "
            "non-negative number, found '-0.1'");
  EXPECT_EQ(error_of(experiment("{K: {uniform: {low: 2, high: 1}}}")),
            "bad.yaml:8:31: scenarios.varied.parameters.K.uniform: low (2) is above high (1)");
  EXPECT_EQ(error_of(experiment("{tau: {normal: {mean: 0.5, std: 0.01, low: 0.9}}}")),
            "bad.yaml:8:23: scenarios.varied.parameters.tau: parameter 'tau': the interval [0.9, "
            "inf] keeps 0 of the distribution, less than 0.01 (too little to draw from)");
  EXPECT_EQ(error_of(experiment("{K: {gamma: {k: 1}}}")).substr(0, 60),
            "bad.yaml:8:22: scenarios.varied.parameters.K.gamma: unknown ");
  EXPECT_EQ(error_of(experiment("{K: {relative: 0.1, uniform: {low: 0, high: 1}}}")),
            "bad.yaml:8:21: scenarios.varied.parameters.K: expected one distribution: normal: "
            "{mean, std, low?, high?}, uniform: {low, high}, lognormal: {mu, sigma} or relative: "
            "<fraction>, found a mapping");
}

// plants/cstr declares UA (jacket heat transfer coefficient x area) in [0, inf).
std::string cstr_experiment(const std::string& scenario_parameters,
                            const std::string& plant_parameters = "{}") {
  return "preset: paper\nplant: {parameters: " + plant_parameters +
         "}\nscenarios:\n  varied:\n    steps: 5\n    setpoints: {Cb: 0.2, V: 100}\n"
         "    parameters: " +
         scenario_parameters +
         "\ncontrollers:\n  pid:\n    plugin: pid\n    settings:\n      loops:\n"
         "        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,\n"
         "           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}\n";
}

TEST(ParametersSection, ValuesAndIntervalsOutsideTheDeclaredRangeAreRefused) {
  EXPECT_EQ(error_of(cstr_experiment("{UA: -1}")),
            "bad.yaml:7:22: scenarios.varied.parameters.UA: parameter 'UA' = -1 is outside its "
            "range [0, inf] declared by plant 'cstr'");
  EXPECT_EQ(error_of(cstr_experiment("{}", "{UA: -1}")),
            "bad.yaml:2:26: plant.parameters.UA: parameter 'UA' = -1 is outside its range [0, inf] "
            "declared by plant 'cstr'");
  EXPECT_EQ(error_of(cstr_experiment("{UA: {uniform: {low: -1, high: 1}}}")),
            "bad.yaml:7:32: scenarios.varied.parameters.UA.uniform: the interval [-1, 1] of "
            "parameter 'UA' reaches outside its range [0, inf] declared by plant 'cstr'");
  EXPECT_EQ(error_of(cstr_experiment("{UA: {normal: {mean: 50000, std: 5000, low: -0.1}}}")),
            "bad.yaml:7:31: scenarios.varied.parameters.UA.normal: the interval [-0.1, inf] of "
            "parameter 'UA' reaches outside its range [0, inf] declared by plant 'cstr'");
  // A relative distribution is truncated to the declared range.
  const auto e = Experiment::parse(cstr_experiment("{UA: {relative: 0.1}}"), "p.yaml");
  const auto& sampled = e->scenario("varied").sampled_parameters;
  ASSERT_EQ(sampled.size(), 1u);
  EXPECT_EQ(sampled[0].low, 0.0);
  EXPECT_EQ(sampled[0].high, std::numeric_limits<double>::infinity());
}

TEST(ParametersSection, ASubEpisodeSetsValuesOnly) {
  EXPECT_EQ(error_of(experiment("{}", "{}", "{K: {relative: 0.1}}")),
            "bad.yaml:11:26: scenarios.varied.sub_episodes[1].parameters.K: a distribution is "
            "drawn once per rollout, for all the sub-episodes of a scenario: give it in the "
            "scenario's parameters, not a sub-episode's");
  EXPECT_EQ(
      error_of(experiment("{K: {relative: 0.1}}", "{}", "{K: 2}")),
      "bad.yaml:11:26: scenarios.varied.sub_episodes[1].parameters.K: parameter 'K' is drawn per "
      "rollout by the scenario's parameters (bad.yaml:8:21): a sub-episode cannot also set it");
}

}  // namespace
}  // namespace gs
