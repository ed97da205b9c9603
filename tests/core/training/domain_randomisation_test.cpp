// Domain randomisation (training.randomise, training_spec.cpp and fitness.cpp;
// docs/uncertainty.md): every training episode draws its plant from its own seed, so the result
// is the same on 1 and 2 threads, differs from the training on the nominal plant, and a training
// without the key is exactly the one before it existed. Refusals with their exact messages.

#include <gtest/gtest.h>

#include <string>

#include "experiment_error.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/training.hpp"

namespace gs {
namespace {

using gs::testing::error_of;

// The first-order lag (K = 2, tau = 0.5 s) stepped to 1.5 under a PI loop, noise off: the
// drawn plants are the only thing random in the training. `randomise`: the entry, if any.
std::string experiment(const std::string& randomise) {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
integrator: {method: dopri5}
loop: {dt: 0.1, controlled: [x]}
scenarios: {step: {steps: 20, setpoints: {x: 1.5}}}
controllers:
  pi:
    plugin: pid
    settings:
      loops: [{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0,
               bounds: {kp: [0, 10], tau_i: [0.05, 5], tau_d: [0, 0.01]}}]
    training:
      optimizer: random_search
      settings: {batch_size: 8}
      scenarios: [step]
      episodes: 2
      evaluations: 32
      noise: false
      seed: 3
)" + (randomise.empty() ? std::string() : "      randomise: " + randomise + "\n");
}

TrainingOutcome trained(const std::string& randomise, std::size_t threads) {
  const auto e = Experiment::parse(experiment(randomise), "randomise.yaml");
  return train(*e, "pi", e->training("pi", ""), threads);
}

constexpr const char* kRandomise =
    "{parameters: {tau: {relative: 0.2}, K: {uniform: {low: 1.5, "
    "high: 2.5}}}}";

TEST(DomainRandomisation, SameOnOneAndTwoThreadsAndNotTheNominalTraining) {
  const TrainingOutcome one = trained(kRandomise, 1);
  const TrainingOutcome two = trained(kRandomise, 2);
  EXPECT_EQ(one.best, two.best);  // bitwise
  EXPECT_EQ(one.best_cost, two.best_cost);
  ASSERT_EQ(one.curve.size(), two.curve.size());
  for (std::size_t i = 0; i < one.curve.size(); ++i)
    EXPECT_EQ(one.curve[i].batch_median, two.curve[i].batch_median);
  const TrainingOutcome nominal = trained("", 2);
  EXPECT_NE(one.best_cost, nominal.best_cost);
  EXPECT_EQ(one.evaluations, nominal.evaluations);
}

TEST(DomainRandomisation, WithoutTheKeyTheTrainingIsUnchanged) {
  const auto e = Experiment::parse(experiment(""), "nominal.yaml");
  const TrainingSpec spec = e->training("pi", "");
  EXPECT_TRUE(spec.randomise.empty());
  // Checkpoints written before the key existed still resume.
  EXPECT_FALSE(training_fingerprint(spec).contains("randomise"));
  const auto r = Experiment::parse(experiment(kRandomise), "randomised.yaml");
  const TrainingSpec randomised = r->training("pi", "");
  ASSERT_EQ(randomised.randomise.size(), 2u);
  EXPECT_EQ(randomised.randomise[0].name, "tau");
  EXPECT_EQ(randomised.randomise[1].name, "K");
  EXPECT_TRUE(training_fingerprint(randomised).contains("randomise"));
}

TEST(DomainRandomisation, Refusals) {
  const std::string at = "bad.yaml:20:";
  const std::string key = "controllers.pi.training.randomise";
  EXPECT_EQ(error_of(experiment("{parameters: {tau: 0.6}}")),
            at + "37: " + key +
                ".parameters.tau: randomise draws parameter 'tau' per training episode: expected "
                "a distribution (normal, uniform, lognormal or relative), found a value (a fixed "
                "value belongs in a training scenario's parameters)");
  EXPECT_EQ(error_of(experiment("{parameters: {}}")),
            at + "31: " + key +
                ".parameters: expected a mapping from plant parameters to distributions (normal, "
                "uniform, lognormal or relative), found an empty mapping");
  EXPECT_EQ(error_of(experiment("{parameter: {tau: {relative: 0.1}}}")),
            at + "19: " + key +
                ".parameter: unknown key 'parameter'; did you mean 'parameters'? (valid keys: "
                "parameters)");
  EXPECT_EQ(error_of(experiment("{parameters: {taux: {relative: 0.1}}}")),
            at + "38: " + key +
                ".parameters.taux: the plant has no parameter named 'taux'; did you mean 'tau'? "
                "(parameters: K, tau)");
  EXPECT_EQ(error_of(experiment("true")),
            at + "18: " + key +
                ": expected a mapping with parameters: {<plant parameter>: <distribution>}, found "
                "'true'");
}

}  // namespace
}  // namespace gs
