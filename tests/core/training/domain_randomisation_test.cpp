// Domain randomisation (training.randomise, training_spec.cpp and fitness.cpp;
// docs/uncertainty.md): every training episode draws its plant from its own seed, so the result
// is the same on 1 and 2 threads, differs from the training on the nominal plant, and a training
// without the key is exactly the one before it existed. Refusals with their exact messages.

#include <gtest/gtest.h>

#include <string>

#include "experiment_error.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/training.hpp"
#include "randomised_pi_training.hpp"

namespace gs {
namespace {

using gs::testing::error_of;

std::string experiment(const std::string& randomise) {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + "\"]\n" +
         gs::testing::randomised_pi_training(randomise);
}

TrainingOutcome trained(const std::string& randomise, std::size_t threads) {
  const auto e = Experiment::parse(experiment(randomise), "randomise.yaml");
  return train(*e, "pi", e->training("pi", ""), threads);
}

constexpr const char* kRandomise = gs::testing::kRandomisedPlants;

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

TEST(DomainRandomisation, AnEntryReplacesTheScenariosOwnDistributionOfThatParameter) {
  // The training scenario draws tau on its own, from a range far from randomise's.
  std::string text = experiment(kRandomise);
  const std::string plain = "setpoints: {x: 1.5}}}";
  text.replace(text.find(plain), plain.size(),
               "setpoints: {x: 1.5}, parameters: {tau: {uniform: {low: 2, high: 3}}}}}");
  const auto own = Experiment::parse(text, "own.yaml");
  const TrainingOutcome replaced = train(*own, "pi", own->training("pi", ""), 2);
  const TrainingOutcome randomised = trained(kRandomise, 2);
  EXPECT_EQ(replaced.best, randomised.best);  // bitwise: the scenario's tau is not drawn at all
  EXPECT_EQ(replaced.best_cost, randomised.best_cost);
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
