// Distributed runs (docs/distributed.md): `mpirun -n 3 gainsched train|run` writes, byte for
// byte, the policy, learning curve and study files of one process with the same seed; a rank
// that cannot load a plugin ends every rank with rank 0 naming it. Built without MPI, every
// test is skipped.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr
};

CommandResult shell(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe)
    return result;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe))
    result.output += buffer.data();
  const int status = ::pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

const std::string kCli = GAINSCHED_CLI;

// Three ranks on a machine that may have fewer cores; no shared-memory single-copy (it needs
// ptrace rights that containers often lack).
std::string mpirun(int ranks) {
  return std::string(GAINSCHED_MPIEXEC) +
         " --oversubscribe --mca btl_vader_single_copy_mechanism " + "none -n " +
         std::to_string(ranks) + " ";
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The paper's CIRL controller trained by PSO, with noise and two episodes per evaluation: seven
// particles over three ranks are slices of 2, 2 and 3.
constexpr const char* kTraining = R"(preset: paper
controllers:
  cirl:
    plugin: cirl
    training:
      optimizer: pso
      settings: {random_candidates: 5, particles: 7, iterations: 3}
      scenarios: training
      episodes: 2
      seed: 11
  tuned:
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
        - {measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08,
           bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
    training:
      optimizer: random_search
      settings: {batch_size: 2}
      scenarios: training
      evaluations: 4
  reference:
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
        - {measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08,
           bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
run:
  controllers: [tuned, reference]
  test_scenarios: [test]
  seeds: 2
  reps: 2
)";

class DistributedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::string(GAINSCHED_MPIEXEC).empty()) {
      GTEST_SKIP() << "built without MPI (configure with -DGAINSCHED_MPI=ON)";
    }
    out_ = fs::temp_directory_path() /
           ("gainsched-distributed-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(out_);
    fs::create_directories(out_);
    experiment_ = (out_ / "experiment.yaml").string();
    std::ofstream(experiment_) << kTraining;
  }
  void TearDown() override {
    if (!out_.empty())
      fs::remove_all(out_);
  }
  fs::path out_;
  std::string experiment_;
};

TEST_F(DistributedTest, ThreeRanksTrainTheSamePolicyAndCurveAsOneProcess) {
  const CommandResult single =
      shell(kCli + " train " + experiment_ + " --controller cirl --threads 2 --out " +
            (out_ / "one").string());
  ASSERT_EQ(single.status, 0) << single.output;
  const CommandResult distributed =
      shell(mpirun(3) + kCli + " train " + experiment_ + " --controller cirl --threads 1 --out " +
            (out_ / "three").string());
  ASSERT_EQ(distributed.status, 0) << distributed.output;
  EXPECT_THAT(distributed.output, HasSubstr("distributed over 3 ranks"));
  EXPECT_THAT(distributed.output, HasSubstr("(3 ranks x 1 thread(s))"));
  // Rank 0 alone reports: one header line, one result line.
  const auto count = [&](const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
      ++n;
    return n;
  };
  EXPECT_EQ(count(distributed.output, "training 'cirl' with pso"), 1u) << distributed.output;
  EXPECT_EQ(count(distributed.output, "results in"), 1u) << distributed.output;

  const std::string curve = read_text(out_ / "one" / "learning_curve.csv");
  // random_candidates + particles x iterations = 5 + 21 evaluations, in 4 batches.
  EXPECT_THAT(curve, HasSubstr("\n3,26,"));
  EXPECT_EQ(read_text(out_ / "three" / "learning_curve.csv"), curve);
  EXPECT_EQ(read_text(out_ / "three" / "policy.json"), read_text(out_ / "one" / "policy.json"));
  const auto one = nlohmann::json::parse(read_text(out_ / "one" / "summary.json"));
  const auto three = nlohmann::json::parse(read_text(out_ / "three" / "summary.json"));
  EXPECT_EQ(three["ranks"], 3);
  EXPECT_EQ(three["failed_evaluations"], one["failed_evaluations"]);
  EXPECT_EQ(three["evaluations"], 26);
}

// `run` trains every seed across the ranks (batches of 2 over 3 ranks leave one rank idle) and
// writes every file of the single-process run, identical but for the wall-clock times.
TEST_F(DistributedTest, ThreeRanksRunTheSameStudyAsOneProcess) {
  // Both into the same folder, moved aside in turn: the plot scripts name their output path.
  const std::string run = " run " + experiment_ + " --threads 1 --out " + (out_ / "study").string();
  const CommandResult single = shell(kCli + run);
  ASSERT_EQ(single.status, 0) << single.output;
  fs::rename(out_ / "study", out_ / "one");
  const CommandResult distributed = shell(mpirun(3) + kCli + run);
  ASSERT_EQ(distributed.status, 0) << distributed.output;
  fs::rename(out_ / "study", out_ / "three");
  std::size_t compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(out_ / "one")) {
    if (!entry.is_regular_file())
      continue;
    const fs::path relative = fs::relative(entry.path(), out_ / "one");
    ASSERT_TRUE(fs::exists(out_ / "three" / relative)) << relative;
    if (relative == "summary.json" || relative == "summary.md")
      continue;  // they hold timings
    EXPECT_EQ(read_text(out_ / "three" / relative), read_text(entry.path())) << relative;
    ++compared;
  }
  EXPECT_GE(compared, 6u);  // policies, curves, trajectories, metrics, experiment copy
  auto one = nlohmann::json::parse(read_text(out_ / "one" / "summary.json"));
  auto three = nlohmann::json::parse(read_text(out_ / "three" / "summary.json"));
  EXPECT_EQ(three["test_reward"], one["test_reward"]);
  EXPECT_EQ(three["metrics_median"], one["metrics_median"]);
}

// A controller plugin that does not load on rank 2 (a broken file first on its plugin path):
// every rank stops, none hangs, and rank 0 says which rank failed and why (bad input: status 2).
TEST_F(DistributedTest, APluginThatFailsToLoadOnOneRankEndsTheRunWithItsMessage) {
  const fs::path broken = out_ / "broken-plugins";
  fs::create_directories(broken);
  std::ofstream(broken / "gainsched-controller-cirl.so") << "not a shared library";
  const std::string train =
      kCli + " train " + experiment_ + " --controller cirl --out " + (out_ / "t").string();
  const CommandResult r = shell(
      mpirun(2) + train + " : -n 1 env GAINSCHED_PLUGIN_PATH=" + broken.string() + " " + train);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: rank 2 of 3 failed while loading the experiment: " +
                                  experiment_ + ":4:13: controllers.cirl.plugin: cannot load '" +
                                  (broken / "gainsched-controller-cirl.so").string()));
  EXPECT_THAT(r.output, Not(HasSubstr("MPI_ABORT")));
  EXPECT_FALSE(fs::exists(out_ / "t" / "policy.json"));
}

// The same on rank 0 (here the optimizer plugin): rank 0 prints its own error and the other
// ranks, which loaded everything, leave with it.
TEST_F(DistributedTest, APluginThatFailsToLoadOnRankZeroEndsEveryRank) {
  const fs::path broken = out_ / "broken-plugins";
  fs::create_directories(broken);
  std::ofstream(broken / "gainsched-optimizer-pso.so") << "not a shared library";
  const std::string train =
      kCli + " train " + experiment_ + " --controller cirl --out " + (out_ / "t").string();
  const CommandResult r = shell(mpirun(1) + "env GAINSCHED_PLUGIN_PATH=" + broken.string() + " " +
                                train + " : -n 2 " + train);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: " + experiment_ +
                                  ":6:18: controllers.cirl.training.optimizer: cannot load '" +
                                  (broken / "gainsched-optimizer-pso.so").string()));
  EXPECT_THAT(r.output, Not(HasSubstr("rank 1")));
  EXPECT_THAT(r.output, Not(HasSubstr("MPI_ABORT")));
}

TEST_F(DistributedTest, CommandsThatDoNotSplitTheirWorkRefuseToRunOnSeveralRanks) {
  const CommandResult r = shell(mpirun(2) + kCli + " simulate " + experiment_ +
                                " --controller reference --out " + (out_ / "s").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: only 'train' and 'run' run distributed; start "
                                  "'simulate' without mpirun"));
  EXPECT_FALSE(fs::exists(out_ / "s"));
}

}  // namespace
