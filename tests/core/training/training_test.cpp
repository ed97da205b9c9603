// Training end to end with the random_search optimizer: determinism across thread counts,
// budgets, learning curves, and failed evaluations.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "first_order_experiment.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "reference_pid.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

// The paper's static PID, tuned by random search on the normal training scenario.
const std::string kStaticPid = R"(
preset: paper
controllers:
  static_pid:
    plugin: pid
    settings:
      )" + testing::kReferencePidLoops +
                               R"(
    training:
      optimizer: random_search
      settings: {batch_size: 8}
      scenarios: [training]
      episodes: 2
      evaluations: 24
      seed: 11
      budgets:
        tiny: {evaluations: 8, episodes: 1}
)";

TEST(Training, SameSeedSameResultOnOneAndTwoThreads) {
  const auto experiment = Experiment::parse(kStaticPid, "train.yaml");
  const TrainingSpec spec = experiment->training("static_pid", "");
  const TrainingOutcome one = train(*experiment, "static_pid", spec, 1);
  const TrainingOutcome two = train(*experiment, "static_pid", spec, 2);
  EXPECT_EQ(one.threads, 1u);
  EXPECT_EQ(two.threads, 2u);
  EXPECT_EQ(one.best, two.best);  // bitwise
  EXPECT_EQ(one.best_cost, two.best_cost);
  ASSERT_EQ(one.curve.size(), 3u);
  for (std::size_t i = 0; i < one.curve.size(); ++i) {
    EXPECT_EQ(one.curve[i].batch_median, two.curve[i].batch_median);
    EXPECT_EQ(one.curve[i].evaluations, 8 * (i + 1));
  }
  EXPECT_EQ(one.evaluations, 24u);
  // The best cost never gets worse, and is the best of the batches.
  EXPECT_LE(one.curve[2].best, one.curve[1].best);
  EXPECT_EQ(one.best_cost,
            std::min({one.curve[0].batch_best, one.curve[1].batch_best, one.curve[2].batch_best}));
}

TEST(Training, TheBestCostIsTheMeanOfItsNoisyReturns) {
  const auto experiment = Experiment::parse(kStaticPid, "train.yaml");
  TrainingSpec spec = experiment->training("static_pid", "");
  spec.noise = false;
  spec.evaluations = 8;
  const TrainingOutcome outcome = train(*experiment, "static_pid", spec, 2);
  // Without noise both returns are equal: the fitness is one training return.
  FitnessEvaluator evaluator(*experiment, "static_pid", spec, 1);
  EXPECT_DOUBLE_EQ(evaluator.evaluate_one(outcome.best, 0, 0), outcome.best_cost);
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  experiment->create_controller("static_pid"));
  loop.controller().set_parameters(outcome.best);
  EXPECT_DOUBLE_EQ(loop.run(experiment->scenario("training"), 0, false).total_cost,
                   outcome.best_cost);
}

TEST(Training, DifferentSeedsExploreDifferently) {
  const auto experiment = Experiment::parse(kStaticPid, "train.yaml");
  TrainingSpec spec = experiment->training("static_pid", "tiny");
  const TrainingOutcome a = train(*experiment, "static_pid", spec, 2);
  spec.seed = 12;
  const TrainingOutcome b = train(*experiment, "static_pid", spec, 2);
  EXPECT_NE(a.best, b.best);
}

TEST(Training, NamedBudgetsOverrideTheSection) {
  const auto experiment = Experiment::parse(kStaticPid, "train.yaml");
  const TrainingSpec tiny = experiment->training("static_pid", "tiny");
  EXPECT_EQ(tiny.evaluations, 8u);
  EXPECT_EQ(tiny.episodes, 1u);
  EXPECT_EQ(tiny.seed, 11u);
  EXPECT_EQ(tiny.scenarios, (std::vector<std::string>{"training"}));
  try {
    experiment->training("static_pid", "huge");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no budget named 'huge' (budgets: tiny)"));
  }
}

TEST(Training, BadTrainingSectionsAreRefused) {
  const auto error_of = [](const std::string& training) {
    try {
      Experiment::parse(std::string(R"(
preset: paper
controllers:
  p:
    plugin: pid
    settings:
      loops: [{measured: V, input: Fin, kp: 0.5, tau_i: 1, tau_d: 0.1,
               bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}]
    training: )") + training +
                            "\n",
                        "t.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("{optimizer: random_search, scenarios: [trainig]}"),
              HasSubstr("controllers.p.training.scenarios[0]: no scenario named 'trainig'; did "
                        "you mean 'training'?"));
  EXPECT_THAT(error_of("{optimizer: random_serch, scenarios: training}"),
              HasSubstr("no optimizer plugin named 'random_serch'; did you mean 'random_search'?"));
  EXPECT_THAT(error_of("{optimizer: random_search, scenarios: training, episodes: 0}"),
              HasSubstr("training.episodes: expected at least 1 episode"));
  EXPECT_THAT(error_of("{optimizer: random_search, scenarios: training, settings: {batch: 3}}"),
              HasSubstr("unknown key 'batch'; did you mean 'batch_size'?"));
  EXPECT_THAT(error_of("{optimizer: random_search, scenarios: training, epochs: 3}"),
              HasSubstr("training.epochs: unknown key 'epochs'"));
  EXPECT_THAT(error_of("{optimizer: random_search, scenarios: training, budgets: {q: {seed: 1}}}"),
              HasSubstr("training.budgets.q.seed: unknown key 'seed'"));
}

TEST(Training, FailedIntegrationsArePenalisedAndCounted) {
  const std::string yaml = gs::testing::first_order_pid_experiment(
      GAINSCHED_TEST_PLUGIN_DIR, "fragile",
      "{optimizer: random_search, scenarios: step, evaluations: 40, failure_cost: 1000, "
      "noise: false}");
  const auto experiment = Experiment::parse(yaml, "fragile.yaml");
  const TrainingOutcome outcome = train(*experiment, "p", experiment->training("p", ""), 2);
  EXPECT_GT(outcome.failures, 0u);
  EXPECT_LT(outcome.failures, 40u);
  EXPECT_LT(outcome.best_cost, 1000.0);
}

}  // namespace
}  // namespace gs
