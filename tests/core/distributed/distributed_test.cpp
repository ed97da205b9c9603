// Distributed runs (docs/distributed.md): `mpirun -n 3 gainsched train|run` writes, byte for
// byte, the policy, learning curve and study files of one process with the same seed; a rank
// that cannot load a plugin ends every rank with rank 0 naming it. Built without MPI, every
// test is skipped.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "first_order_experiment.hpp"
#include "randomised_pi_training.hpp"
#include "reference_pid.hpp"
#include "test_folder.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using gs::testing::ChildProcess;
using gs::testing::CommandResult;
using gs::testing::read_text;

CommandResult shell(const std::string& command) {
  return gs::testing::run_shell(command);
}

const std::string kCli = GAINSCHED_CLI;

// Three ranks on a machine that may have fewer cores; no shared-memory single-copy (it needs
// ptrace rights that containers often lack).
std::vector<std::string> mpirun_arguments(int ranks) {
  return {GAINSCHED_MPIEXEC,
          "--oversubscribe",
          "--mca",
          "btl_vader_single_copy_mechanism",
          "none",
          "-n",
          std::to_string(ranks)};
}

std::string mpirun(int ranks) {
  std::string command;
  for (const auto& argument : mpirun_arguments(ranks))
    command += argument + " ";
  return command;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}

// Every file of study `one` is in study `other`, byte for byte but for the summaries (which hold
// timings and the ranks); returns how many were compared.
std::size_t expect_same_study(const fs::path& one, const fs::path& other) {
  std::size_t compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(one)) {
    if (!entry.is_regular_file())
      continue;
    const fs::path relative = fs::relative(entry.path(), one);
    EXPECT_TRUE(fs::exists(other / relative)) << relative;
    if (relative == "summary.json" || relative == "summary.md")
      continue;
    EXPECT_EQ(read_text(other / relative), read_text(entry.path())) << relative;
    ++compared;
  }
  const auto a = nlohmann::json::parse(read_text(one / "summary.json"));
  const auto b = nlohmann::json::parse(read_text(other / "summary.json"));
  EXPECT_EQ(b["test_reward"], a["test_reward"]);
  EXPECT_EQ(b["metrics_median"], a["metrics_median"]);
  return compared;
}

// The paper's CIRL controller trained by PSO, with noise and two episodes per evaluation: seven
// particles over three ranks are slices of 2, 2 and 3.
const std::string kTraining = std::string(R"(preset: paper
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
      )") + gs::testing::kReferencePidLoops +
                              R"(
    training:
      optimizer: random_search
      settings: {batch_size: 2}
      scenarios: training
      evaluations: 4
  reference:
    plugin: pid
    settings:
      )" + gs::testing::kReferencePidLoops +
                              R"(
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
    out_ = gs::testing::fresh_test_folder("distributed");
    experiment_ = (out_ / "experiment.yaml").string();
    std::ofstream(experiment_) << kTraining;
  }
  void TearDown() override {
    if (!out_.empty())
      fs::remove_all(out_);
  }
  // Runs the study of the experiment file in one process and on `ranks` ranks, into the same
  // folder moved aside in turn (the plot scripts name their output path), to out_/one and
  // out_/distributed; returns the distributed run's output.
  std::string run_study_both_ways(int ranks) {
    const std::string run =
        " run " + experiment_ + " --threads 1 --out " + (out_ / "study").string();
    const CommandResult single = shell(kCli + run);
    EXPECT_EQ(single.status, 0) << single.output;
    fs::rename(out_ / "study", out_ / "one");
    const CommandResult distributed = shell(mpirun(ranks) + kCli + run);
    EXPECT_EQ(distributed.status, 0) << distributed.output;
    fs::rename(out_ / "study", out_ / "distributed");
    return distributed.output;
  }

  // Trains `controller` in one process on `threads` threads into out_/one, then on `ranks` ranks
  // of one thread each into out_/distributed; returns the distributed run's result.
  CommandResult train_both_ways(const std::string& controller, int threads, int ranks) {
    const std::string train = " train " + experiment_ + " --controller " + controller;
    const CommandResult single = shell(kCli + train + " --threads " + std::to_string(threads) +
                                       " --out " + (out_ / "one").string());
    EXPECT_EQ(single.status, 0) << single.output;
    return shell(mpirun(ranks) + kCli + train + " --threads 1 --out " +
                 (out_ / "distributed").string());
  }

  fs::path out_;
  std::string experiment_;
};

TEST_F(DistributedTest, ThreeRanksTrainTheSamePolicyAndCurveAsOneProcess) {
  const CommandResult distributed = train_both_ways("cirl", 2, 3);
  ASSERT_EQ(distributed.status, 0) << distributed.output;
  EXPECT_THAT(distributed.output, HasSubstr("distributed over 3 ranks"));
  EXPECT_THAT(distributed.output, HasSubstr("(3 ranks x 1 thread(s))"));
  // Rank 0 alone reports: one header line, one result line.
  EXPECT_EQ(count(distributed.output, "training 'cirl' with pso"), 1u) << distributed.output;
  EXPECT_EQ(count(distributed.output, "results in"), 1u) << distributed.output;

  const std::string curve = read_text(out_ / "one" / "learning_curve.csv");
  // random_candidates + particles x iterations = 5 + 21 evaluations, in 4 batches.
  EXPECT_THAT(curve, HasSubstr("\n3,26,"));
  EXPECT_EQ(read_text(out_ / "distributed" / "learning_curve.csv"), curve);
  EXPECT_EQ(read_text(out_ / "distributed" / "policy.json"),
            read_text(out_ / "one" / "policy.json"));
  const auto one = nlohmann::json::parse(read_text(out_ / "one" / "summary.json"));
  const auto three = nlohmann::json::parse(read_text(out_ / "distributed" / "summary.json"));
  EXPECT_EQ(three["ranks"], 3);
  EXPECT_EQ(three["failed_evaluations"], one["failed_evaluations"]);
  EXPECT_EQ(three["evaluations"], 26);
}

// `run` gives each training to a team of ranks: two trainings on three ranks are trained by
// rank 0 and by ranks 1-2 together (each batch of 2 split over them), and every file is that of
// the single-process run, but for the wall-clock times.
TEST_F(DistributedTest, ThreeRanksRunTheSameStudyAsOneProcess) {
  const std::string output = run_study_both_ways(3);
  EXPECT_THAT(output, HasSubstr("tuned: seed 0 (1/2) trained with random_search on rank 0: "
                                "best cost"));
  EXPECT_THAT(output, HasSubstr("tuned: seed 1 (2/2) trained with random_search on ranks 1-2: "
                                "best cost"));
  EXPECT_GE(expect_same_study(out_ / "one", out_ / "distributed"), 6u);
}

// More trainings than ranks: four over three teams of one rank (rank 0 takes the fourth), each
// training whole; rank 0 prints every team's outcome as it arrives.
TEST_F(DistributedTest, MoreTrainingsThanRanksGiveEveryRankWholeTrainings) {
  std::string text = kTraining;
  const std::string controllers = "controllers: [tuned, reference]";
  text.replace(text.find(controllers), controllers.size(), "controllers: [cirl, tuned, reference]");
  std::ofstream(experiment_) << text;
  const std::string output = run_study_both_ways(3);
  EXPECT_THAT(output, HasSubstr("cirl: seed 11 (1/2) trained with pso on rank 0:"));
  EXPECT_THAT(output, HasSubstr("cirl: seed 12 (2/2) trained with pso on rank 1:"));
  EXPECT_THAT(output, HasSubstr("tuned: seed 0 (1/2) trained with random_search on rank 2:"));
  EXPECT_THAT(output, HasSubstr("tuned: seed 1 (2/2) trained with random_search on rank 0:"));
  EXPECT_EQ(count(output, " trained with "), 4u) << output;
  EXPECT_GE(expect_same_study(out_ / "one", out_ / "distributed"), 10u);
}

// A test scenario that draws its plant (docs/uncertainty.md): two ranks evaluate the same
// plants, rollout by rollout, as one process, and report the same robustness table.
TEST_F(DistributedTest, TwoRanksDrawTheSamePlantsAsOneProcess) {
  std::ofstream(experiment_)
      << "include: "
      << (fs::path(GAINSCHED_SOURCE_DIR) / "examples/first_order/uncertainty.yaml").string()
      << "\nrun: {controllers: [pi], test_scenarios: [nominal, drawn], "
         "seed: 1, reps: 4}\n";
  run_study_both_ways(2);
  EXPECT_GE(expect_same_study(out_ / "one", out_ / "distributed"), 2u);
  const auto one = nlohmann::json::parse(read_text(out_ / "one" / "summary.json"));
  const auto two = nlohmann::json::parse(read_text(out_ / "distributed" / "summary.json"));
  ASSERT_TRUE(one.contains("drawn_parameters")) << one.dump();
  EXPECT_EQ(one["drawn_parameters"]["drawn"]["rollouts"].size(), 4u);
  EXPECT_EQ(two["drawn_parameters"], one["drawn_parameters"]);
  EXPECT_EQ(two["robustness"], one["robustness"]);
}

// Domain randomisation (training.randomise): every training episode draws its plant from its
// own seed, so two ranks train the policy and curve of one process.
TEST_F(DistributedTest, TwoRanksTrainOnTheSameDrawnPlantsAsOneProcess) {
  std::ofstream(experiment_) << gs::testing::randomised_pi_training(gs::testing::kRandomisedPlants);
  const CommandResult distributed = train_both_ways("pi", 1, 2);
  ASSERT_EQ(distributed.status, 0) << distributed.output;
  EXPECT_THAT(distributed.output, HasSubstr("distributed over 2 ranks"));
  EXPECT_EQ(read_text(out_ / "distributed" / "learning_curve.csv"),
            read_text(out_ / "one" / "learning_curve.csv"));
  EXPECT_EQ(read_text(out_ / "distributed" / "policy.json"),
            read_text(out_ / "one" / "policy.json"));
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
                                  experiment_ + ":4:13: controllers.cirl.plugin: '" +
                                  (broken / "gainsched-controller-cirl.so").string() +
                                  "' is not a usable plugin file: it is 20 bytes long"));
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
  EXPECT_THAT(r.output,
              HasSubstr("error: " + experiment_ + ":6:18: controllers.cirl.training.optimizer: '" +
                        (broken / "gainsched-optimizer-pso.so").string() +
                        "' is not a usable plugin file: it is 20 bytes long"));
  EXPECT_THAT(r.output, Not(HasSubstr("rank 1")));
  EXPECT_THAT(r.output, Not(HasSubstr("MPI_ABORT")));
}

// A first-order plant whose model throws where GAINSCHED_TEST_FAULTY_NODE is set (a test
// plugin), trained by random search in batches of 6: on three ranks, rank 2 evaluates members 4-5.
std::string faulty_node_experiment() {
  return gs::testing::first_order_pid_experiment(
      GAINSCHED_TEST_PLUGIN_DIR, "faulty_node",
      "{optimizer: random_search, settings: {batch_size: 6}, scenarios: step, evaluations: 24, "
      "noise: false}",
      "run: {controllers: [p], test_scenarios: [step], seeds: 2, reps: 1}\n");
}

// A plugin that throws while rank 2 evaluates its slice of a batch: the training ends on every
// rank, none hangs, and rank 0 names the rank and the plugin's error.
TEST_F(DistributedTest, APluginThatThrowsDuringEvaluationOnOneRankEndsTheTraining) {
  std::ofstream(experiment_) << faulty_node_experiment();
  const std::string train =
      kCli + " train " + experiment_ + " --threads 1 --out " + (out_ / "t").string();
  const CommandResult r =
      shell(mpirun(2) + train + " : -n 1 env GAINSCHED_TEST_FAULTY_NODE=1 " + train);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: rank 2 of 3: plant plugin 'faulty_node' failed in "
                                  "scenario 'step', sub-episode 0, step 0: the model library of "
                                  "this node is missing"));
  EXPECT_EQ(count(r.output, "error:"), 1u) << r.output;
  EXPECT_FALSE(fs::exists(out_ / "t" / "policy.json"));
}

// The same in a study, where the job is two teams (rank 0; ranks 1-2) training at once and no
// collective can carry the error to every rank: the failing team's leader tells rank 0, which
// prints it and ends the job.
TEST_F(DistributedTest, APluginThatThrowsDuringEvaluationOnOneRankEndsTheStudy) {
  std::ofstream(experiment_) << faulty_node_experiment();
  const std::string run =
      kCli + " run " + experiment_ + " --threads 1 --out " + (out_ / "study").string();
  const CommandResult r =
      shell(mpirun(2) + run + " : -n 1 env GAINSCHED_TEST_FAULTY_NODE=1 " + run);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(
      r.output,
      HasSubstr(
          "error: training 'p' seed 1 on ranks 1-2 failed: rank 2 of 3: plant "
          "plugin 'faulty_node' failed in scenario 'step', sub-episode 0, step 0: "
          "the model library of this node is missing\nthe trainings finished so far are kept in " +
          (out_ / "study" / "progress").string()));
  EXPECT_FALSE(fs::exists(out_ / "study" / "summary.json"));
}

// The pid of the rank `rank` of an mpirun whose command line names `marker`, or -1.
pid_t find_rank(int rank, const std::string& marker) {
  const std::string variable = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const std::string command = read_text(entry.path() / "cmdline");
    if (command.find(marker) == std::string::npos)
      continue;
    const std::string environment = read_text(entry.path() / "environ");
    std::size_t at = 0;
    for (std::size_t end; (end = environment.find('\0', at)) != std::string::npos; at = end + 1) {
      if (environment.compare(at, end - at, variable) == 0)
        return static_cast<pid_t>(std::stol(name));
    }
  }
  return -1;
}

// A rank that dies (kill -9) in the middle of a study: mpirun stops the others with SIGTERM, rank
// 0 says what is kept and how to go on, and the study resumed on two ranks ends with the files of
// an uninterrupted single-process study.
TEST_F(DistributedTest, AStudyWhoseRankIsKilledResumesOnTwoRanksToTheSameResults) {
  // Six trainings (CIRL and a PID, three seeds each), a checkpoint after every batch.
  std::string text = kTraining;
  const std::string controllers = "controllers: [tuned, reference]";
  text.replace(text.find(controllers), controllers.size(), "controllers: [cirl, tuned, reference]");
  const std::string swarm = "particles: 7, iterations: 3}";
  text.replace(text.find(swarm), swarm.size(),
               "particles: 7, iterations: 60}\n      checkpoint_every: 1");
  const std::string seeds = "seeds: 2";
  text.replace(text.find(seeds), seeds.size(), "seeds: 3");
  std::ofstream(experiment_) << text;
  const fs::path study = out_ / "study";
  const std::string run = " run " + experiment_ + " --threads 1 --out " + study.string();
  const CommandResult single = shell(kCli + run);
  ASSERT_EQ(single.status, 0) << single.output;
  fs::rename(study, out_ / "one");

  std::vector<std::string> argv = mpirun_arguments(3);
  argv.insert(argv.end(), {kCli, "run", experiment_, "--threads", "1", "--out", study.string()});
  ChildProcess job(argv, out_ / "killed.log");
  // Once a training is recorded, rank 2 dies without warning, with work still to do.
  const bool started =
      job.wait_for_file(study / "progress" / "cirl-seed0.json", std::chrono::seconds(120));
  ASSERT_TRUE(started) << read_text(out_ / "killed.log");
  const pid_t victim = find_rank(2, study.string());
  ASSERT_GT(victim, 0) << "rank 2 not found";
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  const int status = job.wait();
  const std::string log = read_text(out_ / "killed.log");
  ASSERT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log;
  EXPECT_FALSE(fs::exists(study / "summary.json")) << log;
  EXPECT_THAT(log, HasSubstr("gainsched: stopped by SIGTERM: the study is unfinished; the "
                             "trainings it finished, and the last checkpoints of those it was "
                             "running (training sections with checkpoint_every), are kept in " +
                             (study / "progress").string() +
                             ": continue it with\n  mpirun -n N gainsched run " + experiment_ +
                             " --resume " + study.string()));

  const CommandResult resumed =
      shell(mpirun(2) + kCli + " run " + experiment_ + " --threads 1 --resume " + study.string());
  ASSERT_EQ(resumed.status, 0) << log << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("taken from"));
  RecordProperty("resumed_from_a_checkpoint",
                 resumed.output.find("continues from") != std::string::npos ? "yes" : "no");
  EXPECT_FALSE(fs::exists(study / "progress"));
  EXPECT_GE(expect_same_study(out_ / "one", study), 14u);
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
