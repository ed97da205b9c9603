// Checkpoints: exact JSON for doubles and random engines, optimizer save_state/load_state round
// trips mid-run (random_search, pso, de), and training resumed from a checkpoint of batch k
// ending bitwise where the uninterrupted run ends.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include <unistd.h>

#include "first_order_experiment.hpp"
#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "gainsched/plugin_loader.hpp"
#include "gainsched/random.hpp"
#include "reference_pid.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Bitwise, unlike ==, which calls NaN unequal to itself and -0 equal to +0.
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Through text, as a checkpoint file goes.
nlohmann::json through_text(const nlohmann::json& json) {
  return nlohmann::json::parse(json.dump(1));
}

TEST(ExactJson, EveryDoubleComesBackWithTheSameBits) {
  Random random(3);
  std::vector<double> values{0.0,
                             -0.0,
                             std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::min(),
                             std::numeric_limits<double>::max(),
                             -std::numeric_limits<double>::max(),
                             0.1,
                             1.0 / 3.0,
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN(),
                             -std::numeric_limits<double>::quiet_NaN(),
                             std::bit_cast<double>(std::uint64_t{0x7ff0000000000abcULL})};
  for (int i = 0; i < 20000; ++i)
    values.push_back(std::bit_cast<double>(random.next()));
  const nlohmann::json json = through_text(exact_json(std::span<const double>(values)));
  EXPECT_TRUE(same_bits(exact_doubles(json, "test"), values));
  EXPECT_EQ(exact_json(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(exact_json(std::bit_cast<double>(std::uint64_t{0x7ff8000000000000ULL})),
            "nan(0x7ff8000000000000)");
  EXPECT_THROW(exact_double(nlohmann::json("nan(0x0000000000000001)"), "x"), Error);  // not NaN
  EXPECT_THROW(exact_double(nlohmann::json(nullptr), "x"), Error);
}

TEST(ExactJson, ARandomEngineContinuesItsStream) {
  Random a(17);
  a.normal();  // leaves a spare normal pending: it is part of the state
  Random b(0);
  load_random_state(b, through_text(random_state_json(a)));
  EXPECT_EQ(a.state(), b.state());
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(same_bits(a.normal(), b.normal()));
    ASSERT_EQ(a.next(), b.next());
  }
}

double bumpy(const Candidate& x) {
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = x[i] - 0.05 * static_cast<double>(i + 1);
    sum += d * d + 0.1 * std::sin(7.0 * x[i]);
  }
  return sum;
}

struct OptimizerCase {
  const char* plugin;
  const char* settings;
};

void PrintTo(const OptimizerCase& c, std::ostream* os) {
  *os << c.plugin << " " << c.settings;
}

class OptimizerStateTest : public ::testing::TestWithParam<OptimizerCase> {};

// Two copies of one run, one of them restored from the other's state (as text) after `cut`
// batches, must propose the same candidates, bit for bit, to the end.
TEST_P(OptimizerStateTest, ARestoredCopyContinuesBitForBit) {
  PluginLoader loader;
  const ConfigNode settings = ConfigNode::parse(GetParam().settings, "test.yaml");
  const SearchBox box{{-1, -1, -0.5, 0}, {1, 1, 0.5, 2}};
  for (std::size_t cut : {1u, 2u, 5u}) {
    SCOPED_TRACE("restored after batch " + std::to_string(cut));
    auto original = loader.create_optimizer(GetParam().plugin, OptimizerArgs{settings});
    original->start(box, 42, 400);
    std::size_t batch = 0;
    const auto step = [&](Optimizer& optimizer, std::size_t index) {
      const std::vector<Candidate> candidates = optimizer.ask();
      std::vector<double> costs;
      for (std::size_t m = 0; m < candidates.size(); ++m) {
        // Failed evaluations (NaN) and huge costs must survive the round trip too.
        costs.push_back((index + m) % 7 == 3 ? std::nan("") : bumpy(candidates[m]));
      }
      optimizer.tell(candidates, costs);
      return candidates;
    };
    for (; batch < cut && !original->finished(); ++batch)
      step(*original, batch);
    ASSERT_FALSE(original->finished());

    auto restored = loader.create_optimizer(GetParam().plugin, OptimizerArgs{settings});
    restored->load_state(through_text(original->save_state()));
    EXPECT_EQ(restored->save_state(), original->save_state());
    EXPECT_EQ(restored->evaluations(), original->evaluations());
    std::size_t compared = 0;
    for (; !original->finished(); ++batch) {
      ASSERT_FALSE(restored->finished());
      const std::vector<Candidate> a = step(*original, batch);
      const std::vector<Candidate> b = step(*restored, batch);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t m = 0; m < a.size(); ++m)
        ASSERT_TRUE(same_bits(a[m], b[m])) << batch;
      compared += a.size();
    }
    EXPECT_TRUE(restored->finished());
    EXPECT_GT(compared, 0u);
    EXPECT_TRUE(same_bits(original->best_candidate(), restored->best_candidate()));
    EXPECT_TRUE(same_bits(original->best_cost(), restored->best_cost()));
    EXPECT_EQ(original->evaluations(), restored->evaluations());
  }
}

TEST_P(OptimizerStateTest, AStateOfOtherSettingsOrAnotherOptimizerIsRefused) {
  PluginLoader loader;
  const ConfigNode settings = ConfigNode::parse(GetParam().settings, "test.yaml");
  auto optimizer = loader.create_optimizer(GetParam().plugin, OptimizerArgs{settings});
  optimizer->start(SearchBox{{0, 0}, {1, 1}}, 1, 100);
  const nlohmann::json state = optimizer->save_state();

  const ConfigNode other_settings = ConfigNode::parse("{}", "other.yaml");
  auto other = loader.create_optimizer(GetParam().plugin, OptimizerArgs{other_settings});
  try {
    other->load_state(state);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("the state was saved with settings"));
  }
  nlohmann::json foreign = state;
  foreign["optimizer"] = "something_else";
  EXPECT_THROW(optimizer->load_state(foreign), Error);
  nlohmann::json broken = state;
  broken.erase("best");
  try {
    optimizer->load_state(broken);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("not a valid saved state"));
  }
  // A refused state leaves the optimizer as it was.
  EXPECT_EQ(optimizer->save_state(), state);
}

INSTANTIATE_TEST_SUITE_P(
    Optimizers, OptimizerStateTest,
    ::testing::Values(OptimizerCase{"random_search", "{batch_size: 7}"},
                      // More particles than random candidates: unevaluated particles too.
                      OptimizerCase{"pso",
                                    "{random_candidates: 5, particles: 6, iterations: 9, "
                                    "max_velocity: 0.3}"},
                      OptimizerCase{"pso", "{random_candidates: 12, particles: 6, iterations: 9}"},
                      OptimizerCase{"de", "{popsize: 3, maxiter: 12, tol: 0}"},
                      OptimizerCase{"de", "{popsize: 2, mutation: 0.7, init: random, tol: 0}"}),
    [](const auto& test) { return std::string(test.param.plugin) + std::to_string(test.index); });

// The paper's static PID on the normal training scenario, small enough to train in seconds.
std::string static_pid(const std::string& training) {
  return R"(
preset: paper
controllers:
  static_pid:
    plugin: pid
    settings:
      )" +
         testing::kReferencePidLoops + R"(
    training: )" +
         training + "\n";
}

class TrainingCheckpointTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    folder_ =
        fs::temp_directory_path() / ("gainsched-checkpoint-" + std::to_string(::getpid()) + "-" +
                                     std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path folder_;
};

void expect_same_outcome(const TrainingOutcome& a, const TrainingOutcome& b) {
  EXPECT_TRUE(same_bits(a.best, b.best));
  EXPECT_TRUE(same_bits(a.best_cost, b.best_cost));
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.failures, b.failures);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (std::size_t i = 0; i < a.curve.size(); ++i) {
    EXPECT_EQ(a.curve[i].batch, b.curve[i].batch);
    EXPECT_EQ(a.curve[i].evaluations, b.curve[i].evaluations);
    EXPECT_TRUE(same_bits(a.curve[i].best, b.curve[i].best)) << i;
    EXPECT_TRUE(same_bits(a.curve[i].batch_best, b.curve[i].batch_best)) << i;
    EXPECT_TRUE(same_bits(a.curve[i].batch_median, b.curve[i].batch_median)) << i;
  }
}

// Every checkpoint written (checkpoint_every: 1) is copied aside as the run goes, then the run is
// resumed from the one of batch k and must end exactly as the uninterrupted run did.
TEST_P(TrainingCheckpointTest, AResumedRunEndsBitwiseWhereTheUninterruptedOneEnds) {
  const auto experiment = Experiment::parse(static_pid(GetParam()), "checkpoint.yaml");
  TrainingSpec spec = experiment->training("static_pid", "");
  spec.checkpoint_every = 1;

  const TrainingOutcome plain = train(*experiment, "static_pid", spec, 2);
  ASSERT_GE(plain.curve.size(), 4u);

  TrainingRunOptions options;
  options.threads = 2;
  options.checkpoint_file = folder_ / "checkpoint.json";
  options.progress = [&](const LearningCurvePoint& point, std::size_t) {
    fs::copy_file(options.checkpoint_file,
                  folder_ / ("after" + std::to_string(point.batch) + ".json"));
  };
  const TrainingOutcome checkpointed = train(*experiment, "static_pid", spec, options);
  EXPECT_EQ(checkpointed.checkpoints_written, plain.curve.size());
  EXPECT_FALSE(checkpointed.resumed_at_batch);
  expect_same_outcome(checkpointed, plain);  // checkpointing does not perturb the run

  for (std::size_t k : {std::size_t{1}, std::size_t{3}, plain.curve.size()}) {
    SCOPED_TRACE("resumed at batch " + std::to_string(k));
    TrainingRunOptions resume;
    resume.threads = k % 2 + 1;  // the thread count may change between the two halves
    resume.checkpoint_file = folder_ / "resumed.json";
    resume.resume_from = read_checkpoint(folder_ / ("after" + std::to_string(k - 1) + ".json"));
    EXPECT_EQ(resume.resume_from->next_batch, k);
    ASSERT_EQ(resume.resume_from->curve.size(), k);
    const TrainingOutcome resumed = train(*experiment, "static_pid", spec, resume);
    EXPECT_EQ(resumed.resumed_at_batch, k);
    expect_same_outcome(resumed, plain);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Optimizers, TrainingCheckpointTest,
    ::testing::Values("{optimizer: random_search, settings: {batch_size: 4}, scenarios: training, "
                      "evaluations: 20, seed: 3}",
                      "{optimizer: pso, settings: {random_candidates: 6, particles: 4, "
                      "iterations: 5}, scenarios: training, episodes: 2, seed: 4}",
                      "{optimizer: de, settings: {popsize: 1, maxiter: 4, tol: 0}, "
                      "scenarios: training, seed: 5}"));

TEST(TrainingCheckpoint, AResumeOfAnotherTrainingIsRefusedNamingTheDifference) {
  const auto experiment = Experiment::parse(
      static_pid("{optimizer: random_search, settings: {batch_size: 2}, scenarios: training, "
                 "evaluations: 4, checkpoint_every: 1}"),
      "checkpoint.yaml");
  const TrainingSpec spec = experiment->training("static_pid", "");
  EXPECT_EQ(spec.checkpoint_every, 1u);
  const fs::path file = fs::temp_directory_path() /
                        ("gainsched-checkpoint-refused-" + std::to_string(::getpid()) + ".json");
  TrainingRunOptions options;
  options.threads = 1;
  options.checkpoint_file = file;
  train(*experiment, "static_pid", spec, options);
  TrainingRunOptions resume;
  resume.resume_from = read_checkpoint(file);
  fs::remove(file);

  TrainingSpec other = spec;
  other.seed = 9;
  other.episodes = 2;
  try {
    train(*experiment, "static_pid", other, resume);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("the checkpoint is of another training"));
    EXPECT_THAT(e.what(), HasSubstr("training seed 9 (checkpoint: 0)"));
    EXPECT_THAT(e.what(), HasSubstr("training episodes 2 (checkpoint: 1)"));
  }
  try {
    check_checkpoint_matches(*resume.resume_from, "elsewhere", "pid", spec);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("experiment 'elsewhere'"));
    EXPECT_THAT(e.what(), HasSubstr("controller 'pid' (checkpoint: 'static_pid')"));
  }
  // The cadence is not part of the training: changing it does not stop a resume.
  other = spec;
  other.checkpoint_every = 0;
  EXPECT_NO_THROW(
      check_checkpoint_matches(*resume.resume_from, experiment->name(), "static_pid", other));

  nlohmann::json truncated = to_json(*resume.resume_from);
  truncated.erase("optimizer_state");
  EXPECT_THROW(checkpoint_from_json(truncated, "t.json"), ConfigError);
  EXPECT_THROW(checkpoint_from_json(nlohmann::json{{"format", "other"}}, "t.json"), ConfigError);
  EXPECT_THROW(read_checkpoint(file), ConfigError);  // missing
}

TEST(TrainingCheckpoint, FailedEvaluationsAreCountedAcrossTheResume) {
  const std::string yaml = gs::testing::first_order_pid_experiment(
      GAINSCHED_TEST_PLUGIN_DIR, "fragile",
      "{optimizer: random_search, settings: {batch_size: 8}, scenarios: step, evaluations: 40, "
      "failure_cost: 1000, noise: false, checkpoint_every: 2}");
  const auto experiment = Experiment::parse(yaml, "fragile.yaml");
  const TrainingSpec spec = experiment->training("p", "");
  const fs::path file = fs::temp_directory_path() /
                        ("gainsched-checkpoint-fragile-" + std::to_string(::getpid()) + ".json");
  TrainingRunOptions options;
  options.threads = 2;
  options.checkpoint_file = file;
  std::optional<TrainingCheckpoint> at_batch_2;
  options.progress = [&](const LearningCurvePoint& point, std::size_t) {
    if (point.batch == 1)
      at_batch_2 = read_checkpoint(file);
  };
  const TrainingOutcome plain = train(*experiment, "p", spec, options);
  fs::remove(file);
  ASSERT_TRUE(at_batch_2);
  EXPECT_EQ(at_batch_2->next_batch, 2u);
  EXPECT_EQ(plain.checkpoints_written, 2u);  // after batches 2 and 4 of 5
  ASSERT_GT(plain.failures, 0u);

  TrainingRunOptions resume;
  resume.threads = 1;
  resume.resume_from = at_batch_2;
  const TrainingOutcome resumed = train(*experiment, "p", spec, resume);
  EXPECT_EQ(resumed.checkpoints_written, 0u);  // no checkpoint file given
  expect_same_outcome(resumed, plain);
}

TEST(TrainingCheckpoint, AnOptimizerThatCannotSaveItsStateTrainsWithoutCheckpoints) {
  const auto experiment = Experiment::parse(
      std::string("plugin_paths: [\"") + GAINSCHED_TEST_PLUGIN_DIR + "\"]\n" +
          static_pid("{optimizer: forgetful, scenarios: training, evaluations: 14, "
                     "checkpoint_every: 1}"),
      "forgetful.yaml");
  const fs::path file = fs::temp_directory_path() /
                        ("gainsched-checkpoint-forgetful-" + std::to_string(::getpid()) + ".json");
  TrainingRunOptions options;
  options.threads = 1;
  options.checkpoint_file = file;
  std::vector<std::string> warnings;
  options.warning = [&](const std::string& message) { warnings.push_back(message); };
  const TrainingOutcome outcome =
      train(*experiment, "static_pid", experiment->training("static_pid", ""), options);
  EXPECT_EQ(outcome.evaluations, 14u);
  EXPECT_EQ(outcome.checkpoints_written, 0u);
  EXPECT_FALSE(fs::exists(file));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_THAT(warnings[0], HasSubstr("optimizer plugin 'forgetful' cannot save its state"));
}

}  // namespace
}  // namespace gs
