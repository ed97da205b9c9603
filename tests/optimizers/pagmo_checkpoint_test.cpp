// The pagmo bridge's checkpoints: save_state/load_state round trips mid-run for every algorithm,
// refused states, and `gainsched train --resume` from a checkpoint of batch k writing the same
// policy.json and learning_curve.csv bytes as the uninterrupted run.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "gainsched/plugin_loader.hpp"
#include "reference_pid.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

bool pagmo_built() {
  try {
    PluginLoader().find(PluginKind::optimizer, "pagmo");
    return true;
  } catch (const PluginNotFoundError&) {
    return false;
  }
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

nlohmann::json through_text(const nlohmann::json& json) {
  return nlohmann::json::parse(json.dump(1));
}

double bumpy(const Candidate& x) {
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = x[i] - 0.05 * static_cast<double>(i + 1);
    sum += d * d + 0.1 * std::sin(7.0 * x[i]);
  }
  return sum;
}

// One ask/tell step; every seventh cost is NaN (a failed evaluation), which must replay too.
std::vector<Candidate> step(Optimizer& optimizer, std::size_t batch) {
  const std::vector<Candidate> candidates = optimizer.ask();
  std::vector<double> costs;
  for (std::size_t m = 0; m < candidates.size(); ++m)
    costs.push_back((batch + m) % 7 == 3 ? std::nan("") : bumpy(candidates[m]));
  optimizer.tell(candidates, costs);
  return candidates;
}

class PagmoStateTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (!pagmo_built())
      GTEST_SKIP() << "the pagmo plugin was not built (pagmo2 missing?)";
  }
  PluginLoader loader_;
};

// Two copies of one run, one of them restored from the other's state (as text) after `cut`
// batches, must propose the same candidates, bit for bit, to the end.
TEST_P(PagmoStateTest, ARestoredCopyContinuesBitForBit) {
  const ConfigNode settings = ConfigNode::parse(GetParam(), "test.yaml");
  const SearchBox box{{-1, -1, -0.5, 0}, {1, 1, 0.5, 2}};
  for (std::size_t cut : {0u, 1u, 2u, 5u}) {
    SCOPED_TRACE("restored after batch " + std::to_string(cut));
    auto original = loader_.create_optimizer("pagmo", OptimizerArgs{settings});
    original->start(box, 42, 200);
    std::size_t batch = 0;
    for (; batch < cut && !original->finished(); ++batch)
      step(*original, batch);
    ASSERT_FALSE(original->finished());
    const std::size_t before = original->evaluations();

    auto restored = loader_.create_optimizer("pagmo", OptimizerArgs{settings});
    restored->load_state(through_text(original->save_state()));
    EXPECT_EQ(restored->save_state(), original->save_state());
    EXPECT_EQ(restored->evaluations(), original->evaluations());
    std::size_t compared = 0;
    for (; !original->finished(); ++batch) {
      ASSERT_FALSE(restored->finished());
      const std::vector<Candidate> a = step(*original, batch);
      const std::vector<Candidate> b = step(*restored, batch);
      ASSERT_EQ(a.size(), b.size()) << batch;
      for (std::size_t m = 0; m < a.size(); ++m)
        ASSERT_TRUE(same_bits(a[m], b[m])) << batch;
      compared += a.size();
    }
    EXPECT_TRUE(restored->finished());
    EXPECT_EQ(original->evaluations(), 200u);
    EXPECT_EQ(compared, 200u - before);
    EXPECT_GT(compared, 0u);
    EXPECT_TRUE(same_bits(original->best_candidate(), restored->best_candidate()));
    EXPECT_TRUE(same_bits(original->best_cost(), restored->best_cost()));
    EXPECT_EQ(original->evaluations(), restored->evaluations());
  }
}

TEST_P(PagmoStateTest, AStateThatDoesNotFitIsRefusedAndChangesNothing) {
  const ConfigNode settings = ConfigNode::parse(GetParam(), "test.yaml");
  auto optimizer = loader_.create_optimizer("pagmo", OptimizerArgs{settings});
  optimizer->start(SearchBox{{0, 0, 0}, {1, 1, 1}}, 1, 100);
  for (std::size_t batch = 0; batch < 3; ++batch)
    step(*optimizer, batch);
  const nlohmann::json state = optimizer->save_state();
  const std::vector<Candidate> next = [&] {
    auto copy = loader_.create_optimizer("pagmo", OptimizerArgs{settings});
    copy->load_state(state);
    return copy->ask();
  }();

  std::string other_text = GetParam();
  other_text.replace(other_text.find("population: 8"), 13, "population: 9");
  const ConfigNode other_settings = ConfigNode::parse(other_text, "other.yaml");
  auto other = loader_.create_optimizer("pagmo", OptimizerArgs{other_settings});
  try {
    other->load_state(state);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("pagmo: the state was saved with settings"));
  }
  nlohmann::json foreign = state;
  foreign["optimizer"] = "pso";
  EXPECT_THROW(optimizer->load_state(foreign), Error);
  nlohmann::json broken = state;
  broken.erase("batches");
  try {
    optimizer->load_state(broken);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("pagmo: not a valid saved state"));
  }
  // Another first cost sends the run elsewhere: the second batch is not the one saved.
  nlohmann::json diverging = state;
  diverging["batches"][0]["costs"][0] = -1.0;
  try {
    optimizer->load_state(diverging);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("pagmo: the saved run does not replay"));
  }
  nlohmann::json wrong_count = state;
  wrong_count["evaluations"] = 5;
  EXPECT_THROW(optimizer->load_state(wrong_count), Error);

  // The refused states left the optimizer as it was: its state, and its next batch.
  EXPECT_EQ(optimizer->save_state(), state);
  const std::vector<Candidate> asked = optimizer->ask();
  ASSERT_EQ(asked.size(), next.size());
  for (std::size_t m = 0; m < asked.size(); ++m)
    EXPECT_TRUE(same_bits(asked[m], next[m]));
  EXPECT_THROW((void)optimizer->save_state(), Error);  // between ask() and tell()
}

INSTANTIATE_TEST_SUITE_P(Algorithms, PagmoStateTest,
                         ::testing::Values("{algorithm: cmaes, population: 8, ftol: 0, xtol: 0}",
                                           "{algorithm: xnes, population: 8, ftol: 0, xtol: 0}",
                                           "{algorithm: sade, population: 8, ftol: 0, xtol: 0}",
                                           "{algorithm: de1220, population: 8, ftol: 0, xtol: 0}",
                                           "{algorithm: pso_gen, population: 8}"),
                         [](const auto& test) {
                           const std::string text = test.param;
                           const auto start = text.find(": ") + 2;
                           return text.substr(start, text.find(',') - start);
                         });

// ---- gainsched train --resume ---------------------------------------------------------------

using testing::read_text;

testing::CommandResult run_cli(const std::string& arguments) {
  return testing::run_shell(std::string(GAINSCHED_CLI) + " " + arguments);
}

class PagmoResumeTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (!pagmo_built())
      GTEST_SKIP() << "the pagmo plugin was not built (pagmo2 missing?)";
    folder_ = gs::testing::fresh_test_folder("pagmo-resume");
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path folder_;
};

// The checkpoint of batch k comes from the library's train() (copied aside as the run goes,
// so no kill has to land at the right moment); `gainsched train --resume` continues from it.
TEST_P(PagmoResumeTest, AResumedTrainingWritesTheSameFilesAsTheUninterruptedOne) {
  const fs::path file = folder_ / "pagmo.yaml";
  std::ofstream(file) << R"(preset: paper
controllers:
  static_pid:
    plugin: pid
    settings:
      )" << testing::kReferencePidLoops
                      << R"(
    training: {optimizer: pagmo, settings: )"
                      << GetParam() << R"(, scenarios: training,
               evaluations: 40, checkpoint_every: 1, seed: 11}
)";
  const fs::path whole = folder_ / "whole";
  const testing::CommandResult trained =
      run_cli("train " + file.string() + " --threads 2 --out " + whole.string());
  ASSERT_EQ(trained.status, 0) << trained.output;
  EXPECT_THAT(trained.output, ::testing::Not(HasSubstr("cannot save its state")));
  EXPECT_FALSE(fs::exists(whole / "checkpoint.json"));
  const std::string curve = read_text(whole / "learning_curve.csv");
  const auto batches = static_cast<std::size_t>(std::count(curve.begin(), curve.end(), '\n') - 1);
  ASSERT_GE(batches, 4u) << curve;

  const auto experiment = Experiment::load(file);
  const TrainingSpec spec = experiment->training("static_pid", "");
  TrainingRunOptions options;
  options.threads = 1;
  options.checkpoint_file = folder_ / "checkpoint.json";
  options.progress = [&](const LearningCurvePoint& point, std::size_t) {
    fs::copy_file(options.checkpoint_file,
                  folder_ / ("after" + std::to_string(point.batch) + ".json"));
  };
  const TrainingOutcome checkpointed = train(*experiment, "static_pid", spec, options);
  EXPECT_EQ(checkpointed.checkpoints_written, batches);

  for (std::size_t k : {std::size_t{1}, batches / 2, batches - 1}) {
    SCOPED_TRACE("resumed at batch " + std::to_string(k));
    const fs::path resumed = folder_ / ("resumed" + std::to_string(k));
    fs::create_directories(resumed);
    fs::copy_file(folder_ / ("after" + std::to_string(k - 1) + ".json"),
                  resumed / "checkpoint.json");
    const testing::CommandResult r =
        run_cli("train " + file.string() + " --threads 1 --resume " + resumed.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("at batch " + std::to_string(k)));
    EXPECT_EQ(read_text(resumed / "policy.json"), read_text(whole / "policy.json"));
    EXPECT_EQ(read_text(resumed / "learning_curve.csv"), curve);
  }
}

INSTANTIATE_TEST_SUITE_P(Algorithms, PagmoResumeTest,
                         ::testing::Values("{algorithm: cmaes, population: 5}",
                                           "{algorithm: xnes, population: 5}",
                                           "{algorithm: sade, population: 7}",
                                           "{algorithm: de1220, population: 7}",
                                           "{algorithm: pso_gen, population: 4}"),
                         [](const auto& test) {
                           const std::string text = test.param;
                           const auto start = text.find(": ") + 2;
                           return text.substr(start, text.find(',') - start);
                         });

// ---- a study of pagmo trainings, stopped and resumed -----------------------------------------

// A study stopped after its first pagmo training (the log line that records it throws, as a
// kill would end the process there) and resumed from its progress folder takes that training from
// its record, trains the second, and ends with the policies, curves and test rewards of the
// uninterrupted study. The checkpoint inside a training is the one `train --resume` continues from
// (PagmoResumeTest).
TEST(PagmoStudy, AStudyStoppedBetweenTrainingsResumesToTheSameResults) {
  if (!pagmo_built())
    GTEST_SKIP() << "the pagmo plugin was not built (pagmo2 missing?)";
  const auto experiment = Experiment::parse(std::string(R"(preset: paper
controllers:
  static_pid:
    plugin: pid
    settings:
      )") + testing::kReferencePidLoops + R"(
    training: {optimizer: pagmo, settings: {algorithm: sade, population: 7}, scenarios: training,
               evaluations: 20, checkpoint_every: 1, seed: 4}
)",
                                            "study.yaml");
  StudyPlan plan;
  plan.controllers = {"static_pid"};
  plan.test_scenarios = {"test"};
  plan.seeds = 2;
  plan.reps = 2;
  plan.seed = 9;
  const fs::path progress =
      fs::temp_directory_path() / ("gainsched-pagmo-study-" + std::to_string(::getpid()));
  fs::remove_all(progress);

  struct Stop {};
  StudyRunOptions stopped;
  stopped.threads = 2;
  stopped.progress_dir = progress;
  stopped.log = [](const std::string& line) {
    if (line.find("(1/2) trained with pagmo") != std::string::npos)
      throw Stop{};
  };
  EXPECT_THROW(run_study(*experiment, plan, stopped), Stop);
  ASSERT_TRUE(fs::exists(progress / "static_pid-seed0.json"));
  EXPECT_FALSE(fs::exists(progress / "static_pid-seed1.json"));

  std::vector<std::string> log;
  StudyRunOptions resumed = stopped;
  resumed.resume = true;
  resumed.log = [&log](const std::string& line) { log.push_back(line); };
  const StudyResult continued = run_study(*experiment, plan, resumed);
  fs::remove_all(progress);
  const StudyResult whole = run_study(*experiment, plan, 2, [](const std::string&) {});

  ASSERT_GE(log.size(), 2u);
  EXPECT_THAT(log[0], HasSubstr("static_pid: seed"));
  EXPECT_THAT(log[0], HasSubstr("(1/2) taken from"));
  EXPECT_THAT(log[1], HasSubstr("(2/2) trained with pagmo"));
  ASSERT_EQ(continued.policies.size(), 2u);
  ASSERT_EQ(whole.policies.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE("seed " + std::to_string(i));
    EXPECT_TRUE(same_bits(continued.policies[i].parameters, whole.policies[i].parameters));
    EXPECT_TRUE(
        same_bits(continued.policies[i].training.best_cost, whole.policies[i].training.best_cost));
    EXPECT_EQ(continued.policies[i].training.evaluations, whole.policies[i].training.evaluations);
    ASSERT_EQ(continued.policies[i].training.curve.size(), whole.policies[i].training.curve.size());
  }
  ASSERT_EQ(continued.evaluations.size(), whole.evaluations.size());
  for (std::size_t i = 0; i < whole.evaluations.size(); ++i)
    EXPECT_EQ(continued.evaluations[i].rewards, whole.evaluations[i].rewards);
}

}  // namespace
}  // namespace gs
