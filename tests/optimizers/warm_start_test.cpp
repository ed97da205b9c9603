// Warm starts (SearchBox::starting_points, `training.start: configured`): every optimizer asks
// the starting points in its first batch, and a training started from the configured
// controller evaluates its parameters first.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/plugin_loader.hpp"
#include "reference_pid.hpp"

namespace gs {
namespace {

struct WarmStartCase {
  const char* plugin;
  const char* settings;
};

class WarmStart : public ::testing::TestWithParam<WarmStartCase> {};

TEST_P(WarmStart, TheFirstBatchBeginsWithTheStartingPointsAndKeepsTheOtherDraws) {
  PluginLoader loader;
  const ConfigNode settings = ConfigNode::parse(GetParam().settings, "warm_start.yaml");
  const std::vector<double> point{0.25, -0.5, 0.75};
  SearchBox box{{-1.0, -1.0, -1.0}, {1.0, 1.0, 1.0}, {}};
  auto cold = loader.create_optimizer(GetParam().plugin, OptimizerArgs{settings});
  cold->start(box, 7, 1000);
  const std::vector<Candidate> cold_batch = cold->ask();

  box.starting_points = {point};
  auto warm = loader.create_optimizer(GetParam().plugin, OptimizerArgs{settings});
  warm->start(box, 7, 1000);
  const std::vector<Candidate> warm_batch = warm->ask();
  ASSERT_EQ(warm_batch.size(), cold_batch.size());
  ASSERT_GE(warm_batch.size(), 2u);
  EXPECT_EQ(warm_batch[0], point);
  for (std::size_t i = 1; i < warm_batch.size(); ++i)
    EXPECT_EQ(warm_batch[i], cold_batch[i]) << "candidate " << i;
}

INSTANTIATE_TEST_SUITE_P(
    Optimizers, WarmStart,
    ::testing::Values(WarmStartCase{"de", "{popsize: 4, maxiter: 3}"},
                      WarmStartCase{"pso", "{random_candidates: 5, particles: 5, iterations: 3}"},
                      WarmStartCase{"random_search", "{batch_size: 6}"},
                      WarmStartCase{"pagmo", "{algorithm: sade, population: 8, gen: 2}"}),
    [](const auto& test) { return std::string(test.param.plugin); });

TEST(WarmStartTraining, StartConfiguredEvaluatesTheConfiguredParametersFirst) {
  const auto experiment = Experiment::parse(R"(
preset: paper
controllers:
  static_pid:
    plugin: pid
    settings:
      )" + testing::kReferencePidLoops + R"(
    training:
      optimizer: random_search
      settings: {batch_size: 1}
      scenarios: [training]
      episodes: 1
      evaluations: 1
      start: configured
)",
                                            "warm_start.yaml");
  const TrainingSpec spec = experiment->training("static_pid", "");
  EXPECT_TRUE(spec.start_configured);
  EXPECT_EQ(training_fingerprint(spec)["start"], "configured");
  const TrainingOutcome outcome = train(*experiment, "static_pid", spec, 1);
  // One evaluation, of the configured gains: the best is them, bit for bit.
  EXPECT_EQ(outcome.best, experiment->create_controller("static_pid")->parameters());
}

}  // namespace
}  // namespace gs
