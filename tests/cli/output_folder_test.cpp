// Results that cannot be mixed, overwritten or lost, as a user meets them on the command line:
// output folders claimed by one command at a time, "exists, pass --force" for every output, a
// resume refused when the experiment changed (naming the part), policies checked, bad command
// lines refused with a message that says what to do.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "base_experiment.hpp"
#include "cli_runner.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/engine/training/fingerprint.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/testing/sanitizer.hpp"
#include "test_folder.hpp"

namespace {

namespace fs = std::filesystem;
using gs::testing::ChildProcess;
using gs::testing::CommandResult;
using gs::testing::read_text;
using ::testing::HasSubstr;
using ::testing::Not;

CommandResult run(const std::string& arguments) {
  return gs::testing::run_shell(std::string(GAINSCHED_CLI) + " " + arguments);
}

// The reliability cases' base experiment (a first-order plant, one PID loop, a 100-evaluation
// random search), with the plant's gain and the training's checkpoint cadence as parameters.
std::string base_experiment(const std::string& gain = "1.0", const std::string& extra = "") {
  using gs::testing::base_with;
  using gs::testing::replaced;
  std::string text = base_with("K: 1.0", "K: " + gain);
  text = replaced(text, "      evaluations: 100\n",
                  "      evaluations: 100\n      checkpoint_every: 1\n");
  text = replaced(text, "run:\n", "simulate: {controller: p1, scenario: s1, seed: 1}\nrun:\n");
  return text + extra;
}

std::string host_name() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  return name;
}

class OutputFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = gs::testing::fresh_test_folder("outputs");
    base_ = write("base.yaml", base_experiment());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path file = dir_ / name;
    std::ofstream(file) << text;
    return file.string();
  }
  std::string at(const std::string& name) const { return (dir_ / name).string(); }
  // Every file under dir_ whose name marks an unfinished write or a held claim.
  std::vector<std::string> leftovers() const {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (name.find(".tmp.") != std::string::npos || name == ".gainsched.lock")
        found.push_back(entry.path().string());
    }
    return found;
  }
  fs::path dir_;
  std::string base_;
};

TEST_F(OutputFolderTest, AFolderInUseIsRefusedNamingItsHolderAndAStaleClaimIsTakenOver) {
  fs::create_directories(dir_ / "out");
  std::ofstream(dir_ / "out" / ".gainsched.lock")
      << "pid " << ::getpid() << "\nhost " << host_name()
      << "\ncommand gainsched train base.yaml --out out\nstarted 2026-01-01T00:00:00Z\n";
  CommandResult r = run("train " + base_ + " --out " + at("out"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the output folder '" + at("out") + "' is in use by pid " +
                                  std::to_string(::getpid()) + " on " + host_name() +
                                  " (started 2026-01-01T00:00:00Z: gainsched train base.yaml "
                                  "--out out); wait for it to finish or choose another --out"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "policy.json"));

  // The holder of a claim left by a killed process no longer runs: its claim is taken over.
  const pid_t gone = ::fork();
  if (gone == 0)
    ::_exit(0);
  ::waitpid(gone, nullptr, 0);
  std::ofstream(dir_ / "out" / ".gainsched.lock")
      << "pid " << gone << "\nhost " << host_name() << "\ncommand gainsched train\n";
  r = run("train " + base_ + " --out " + at("out"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr("note: taking over " + at("out") +
                        "/.gainsched.lock: its "
                        "holder, pid " +
                        std::to_string(gone) + " on this host (gainsched train), no longer runs"));
  EXPECT_TRUE(leftovers().empty()) << ::testing::PrintToString(leftovers());
}

TEST_F(OutputFolderTest, EveryOutputOfARunIsKeptUnlessForced) {
  ASSERT_EQ(run("run " + base_ + " --out " + at("r")).status, 0);
  EXPECT_TRUE(leftovers().empty()) << ::testing::PrintToString(leftovers());
  fs::remove(dir_ / "r" / "summary.json");
  fs::remove(dir_ / "r" / "summary.md");
  CommandResult r = run("run " + base_ + " --out " + at("r"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("'" + at("r") +
                                  "/learning_curves.csv' already exists: choose "
                                  "another --out or pass --force to overwrite it"));
  fs::remove(dir_ / "r" / "learning_curves.csv");
  r = run("run " + base_ + " --out " + at("r"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("'" + at("r") + "/policies' already exists"));
  EXPECT_EQ(run("run " + base_ + " --out " + at("r") + " --force").status, 0);
}

// With --force an output that is not a file (or not a folder, for `plots`) is refused before the
// run, not when its result is written at the end.
TEST_F(OutputFolderTest, ForcedOutputsThatAreNotFilesAreRefusedBeforeTheRun) {
  fs::create_directories(dir_ / "s");
  ASSERT_EQ(::mkfifo((dir_ / "s" / "summary.json").c_str(), 0600), 0);
  CommandResult r = run("simulate " + base_ + " --out " + at("s") + " --force");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("cannot write '" + at("s") + "/summary.json': it is a FIFO"));
  EXPECT_FALSE(fs::exists(dir_ / "s" / "trajectory.csv"));
  fs::remove(dir_ / "s" / "summary.json");
  std::ofstream(dir_ / "s" / "plots") << "a file where the plots folder goes\n";
  r = run("simulate " + base_ + " --out " + at("s") + " --force --plot");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("cannot write '" + at("s") + "/plots'"));
  EXPECT_FALSE(fs::exists(dir_ / "s" / "trajectory.csv"));
}

TEST_F(OutputFolderTest, AResumedTrainingWithAChangedPlantIsRefusedNamingTheChange) {
  // A checkpoint as a killed `train` leaves it (the library writes it; the CLI would delete it
  // at the end of a finished run).
  const auto experiment = gs::Experiment::load(base_);
  gs::TrainingRunOptions options;
  options.threads = 1;
  options.checkpoint_file = dir_ / "ck" / "checkpoint.json";
  fs::create_directories(dir_ / "ck");
  gs::train(*experiment, "p1", experiment->training("p1", ""), options);
  std::ofstream(dir_ / "ck" / ".policy.json.tmp.99999") << "{\"half";  // a write cut short

  const std::string changed = write("changed.yaml", base_experiment("3.0"));
  CommandResult r = run("train " + changed + " --resume " + at("ck"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: the checkpoint was made for another experiment: "
                                  "plant.parameters.K 3.0 (was 1.0); resume with the experiment "
                                  "as it was, or start the training again"));
  r = run("train " + base_ + " --resume " + at("ck"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("resuming from " + at("ck") + "/checkpoint.json at batch 10"));
  EXPECT_TRUE(leftovers().empty()) << ::testing::PrintToString(leftovers());
  const auto policy = nlohmann::json::parse(read_text(dir_ / "ck" / "policy.json"));
  EXPECT_EQ(policy["gainsched"]["controller"], "p1");
  EXPECT_EQ(policy["gainsched"]["parameters"],
            nlohmann::json::parse(R"(["x.kp", "x.tau_i", "x.tau_d"])"));
  EXPECT_EQ(policy["gainsched"]["fingerprint"], gs::experiment_fingerprint(*experiment, "p1"));
}

TEST_F(OutputFolderTest, AStudyResumedWithAnotherExperimentFileIsRefused) {
  // The progress folder of a study stopped before its first training ended.
  const auto experiment = gs::Experiment::load(base_);
  nlohmann::json plan =
      gs::to_json(gs::parse_study_plan(experiment->document()["run"], *experiment));
  plan["fingerprint"] = gs::experiment_fingerprint(*experiment);
  fs::create_directories(dir_ / "study" / "progress");
  std::ofstream(dir_ / "study" / "progress" / "plan.json") << plan.dump();

  const std::string other = write("other_plant.yaml", base_experiment("3.0"));
  CommandResult r = run("run " + other + " --resume " + at("study"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: the study in '" + at("study") +
                                  "' was made for another experiment: plant.parameters.K 3.0 "
                                  "(was 1.0); resume it with the experiment file as it was"));
  EXPECT_FALSE(fs::exists(dir_ / "study" / "summary.json"));
  r = run("run " + base_ + " --resume " + at("study"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "study" / "summary.json"));
  EXPECT_TRUE(leftovers().empty()) << ::testing::PrintToString(leftovers());
}

TEST_F(OutputFolderTest, TooManyThreadsAreRefusedWithTheCapAndRefusedThreadsEndTheRun) {
  CommandResult r = run("train " + base_ + " --threads 1000 --out " + at("t"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output,
              HasSubstr("--threads: 1000 is not a thread count: expected a whole number from 0 "
                        "to 256"));
  EXPECT_THAT(run("train --help").output, HasSubstr("Worker threads (0: every core; at most 256)"));
  // An address space too small for 256 stacks: the pool says so instead of hanging. (A sanitizer
  // build reserves terabytes of address space and cannot start under such a limit at all.)
#if GAINSCHED_UNDER_SANITIZER
  GTEST_SKIP() << "ulimit -v does not apply to a sanitizer build";
#endif
  r = gs::testing::run_shell("ulimit -v 600000; timeout 120 " + std::string(GAINSCHED_CLI) +
                             " train " + base_ + " --threads 256 --out " + at("t"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: cannot start 256 worker threads: the system refused "
                                  "worker"));
  EXPECT_THAT(r.output, HasSubstr("ask for fewer threads (--threads) or raise the process limits"));
  EXPECT_TRUE(leftovers().empty()) << ::testing::PrintToString(leftovers());
}

TEST_F(OutputFolderTest, PoliciesThatAreBrokenOutOfBoundsOrForeignAreRefused) {
  ASSERT_EQ(run("train " + base_ + " --out " + at("tr")).status, 0);
  const std::string trained = at("tr") + "/policy.json";
  const std::string evaluate =
      "evaluate " + base_ + " --controller p1 --reps 1 --force --out " + at("e") + " --policy ";
  EXPECT_EQ(run(evaluate + trained).status, 0);

  const std::string big =
      write("big.json", R"({"parameters": {"x.kp": 1e999, "x.tau_i": 0.5, "x.tau_d": 0}})");
  CommandResult r = run(evaluate + big);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("error: policy file '" + big + "' is not valid JSON: "));
  EXPECT_THAT(r.output, HasSubstr("number overflow parsing '1e999'"));
  r = run(evaluate + dir_.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("error: policy file '" + dir_.string() + "' is a folder"));

  const std::string high =
      write("high.json", R"({"parameters": {"x.kp": 1000000.0, "x.tau_i": 0.5, "x.tau_d": 0}})");
  r = run(evaluate + high);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("note: policy file '" + high +
                                  "' has no record of what it "
                                  "was trained for"));
  EXPECT_THAT(r.output, HasSubstr("error: policy file '" + high +
                                  "': parameter x.kp is 1000000, "
                                  "outside its bounds [0, 3]"));
  const std::string zero =
      write("zero.json", R"({"parameters": {"x.kp": 1, "x.tau_i": 0.0, "x.tau_d": 0}})");
  EXPECT_THAT(run(evaluate + zero).output,
              HasSubstr("parameter x.tau_i is 0, outside its bounds [0.05, 3]"));

  std::string other = base_experiment();
  other.replace(other.find("name: base"), 10, "name: other_experiment");
  for (auto at_p1 = other.find("p1"); at_p1 != std::string::npos; at_p1 = other.find("p1"))
    other.replace(at_p1, 2, "p2");
  const std::string other_file = write("other.yaml", other);
  const std::string foreign = "evaluate " + other_file +
                              " --controller p2 --reps 1 --force --out " + at("f") + " --policy " +
                              trained;
  r = run(foreign);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("error: policy file '" + trained +
                                  "' was trained for another controller "
                                  "or experiment: this is controller \"p2\" (trained for \"p1\"); "
                                  "experiment \"other_experiment\" (trained for \"base\"); pass "
                                  "--allow-foreign-policy to use it anyway"));
  r = run(foreign + " --allow-foreign-policy");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("used anyway, as --allow-foreign-policy says"));
}

TEST_F(OutputFolderTest, ThePapersPoliciesWithoutARecordAreUsedWithANote) {
  const std::string experiment = write("cirl.yaml", R"(name: cirl_pol
preset: paper
controllers:
  cirl_dist:
    plugin: cirl
)");
  const std::string policy =
      std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/policies/cirl_dist0.json";
  const CommandResult r = run("evaluate " + experiment + " --controller cirl_dist --policy " +
                              policy + " --reps 1 --scenario test --out " + at("o"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("note: policy file '" + policy +
                                  "' has no record of what it "
                                  "was trained for (no \"gainsched\" key): it is used because its "
                                  "parameters fit controller 'cirl_dist'"));
}

TEST_F(OutputFolderTest, CommandLineValuesOutOfRangeOrEmptyAreRefused) {
  CommandResult r = run("simulate " + base_ + " --seed 18446744073709551616 --out " + at("o"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("--seed: 18446744073709551616 is not a seed: expected a whole "
                                  "number from 0 to 18446744073709551615"));
  r = run("simulate " + base_ + " --seed -3 --out " + at("o"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("--seed: -3 is not a seed"));
  EXPECT_THAT(r.output, Not(HasSubstr("1797693134862315")));
  r = run("simulate " + base_ + " --seed 18446744073709551615 --out " + at("o"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("seed 18446744073709551615"));
  for (const std::string& command :
       {"simulate " + base_ + " --out \"\"", "train " + base_ + " --resume \"\"",
        "run " + base_ + " --out \"\""}) {
    r = run(command);
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_THAT(r.output, HasSubstr("an empty folder name: give a folder, or leave the option out "
                                    "for the default"))
        << command;
  }
  EXPECT_FALSE(fs::exists("results/base")) << "an empty --out must not mean the default";
}

TEST_F(OutputFolderTest, MistakesAreReportedWithWhatToDo) {
  CommandResult r = run("frobnicate " + base_);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output,
              HasSubstr("error: unknown command 'frobnicate'; the commands are "
                        "simulate, train, evaluate, run, analyze, design, validate, plugins"));
  EXPECT_THAT(run("simulat " + base_).output, HasSubstr("(did you mean 'simulate'?)"));
  r = run("validate " + dir_.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("cannot read experiment file '" + dir_.string() +
                                  "': it is a folder; give the YAML file itself"));
  r = run("validate " + std::string(300, 'a') + ".yaml");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr(".yaml': File name too long"));

  std::string null_key = base_experiment();
  null_key.replace(null_key.find("  s2:"), 5, "  ~:");
  r = run("validate " + write("nullkey.yaml", null_key));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output,
              HasSubstr("scenarios.null: a key written ~ (or left empty) has no name: give "
                        "it one"));
  r = run("analyze rga " +
          write("rga.yaml", base_experiment("1.0", "analysis:\n  rga: {inputs: {}}\n")) +
          " --out " + at("a"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("analysis.rga.inputs: expected a mapping from input names to "
                                  "their operating values, found an empty mapping"));

  // Stopped before its first checkpoint: the notice does not point to a checkpoint that does
  // not exist, and --resume says why there is none.
  std::string slow = base_experiment();
  slow.replace(slow.find("evaluations: 100"), 16, "evaluations: 100000000");
  slow.replace(slow.find("checkpoint_every: 1"), 19, "checkpoint_every: 1000000");
  const std::string slow_file = write("slow.yaml", slow);
  ChildProcess child({GAINSCHED_CLI, "train", slow_file, "--out", at("t"), "--threads", "1"},
                     dir_ / "term.log");
  ASSERT_TRUE(child.wait_until(
      [&] { return read_text(dir_ / "term.log").find("batch    0") != std::string::npos; },
      std::chrono::seconds(60)));
  ::kill(child.pid(), SIGTERM);
  const int status = child.wait();
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  EXPECT_THAT(read_text(dir_ / "term.log"),
              HasSubstr("gainsched: stopped by SIGTERM: the training is unfinished and kept "
                        "nothing: it was stopped before its first checkpoint (one every 1000000 "
                        "batches); start it again with"));
  EXPECT_FALSE(fs::exists(dir_ / "t" / ".gainsched.lock"))
      << "a stopped command releases its folder";
  r = run("train " + slow_file + " --resume " + at("t"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("'" + at("t") +
                                  "' holds no checkpoint.json, so there is "
                                  "nothing to resume: the training there never reached its first "
                                  "checkpoint"));
}

TEST_F(OutputFolderTest, ARunWritesNothingOutsideItsFolderWhateverItsNames) {
  // The loader refuses such names; whichever layer refuses, nothing lands outside --out.
  std::string hostile = base_experiment();
  for (auto at_p1 = hostile.find("p1"); at_p1 != std::string::npos;
       at_p1 = hostile.find("p1", at_p1 + 30)) {
    hostile.replace(at_p1, 2, "\"../../../ESCAPED_CTRL\"");
  }
  fs::create_directories(dir_ / "a" / "b");
  const std::string file = write("a/b/ctrl.yaml", hostile);
  const CommandResult r =
      gs::testing::run_shell("cd " + at("a/b") + " && " + std::string(GAINSCHED_CLI) + " run " +
                             file + " --out out_run --force 2>&1");
  EXPECT_EQ(r.status, 2) << r.output;
  for (const auto& entry : fs::recursive_directory_iterator(dir_)) {
    if (entry.path().filename().string().find("ESCAPED") != std::string::npos)
      ADD_FAILURE() << "written: " << entry.path();
  }
}

TEST_F(OutputFolderTest, PlotsAppearWholeOrNotAtAll) {
  ASSERT_EQ(run("run " + base_ + " --out " + at("r") + " --threads 1").status, 0);
  if (gs::testing::run_shell("gnuplot --version").status != 0)
    GTEST_SKIP() << "gnuplot is not installed";
  for (const char* figure :
       {"tracking_s1.png", "tracking_s1.svg", "learning_curves.png", "learning_curves.svg"}) {
    EXPECT_GT(fs::file_size(dir_ / "r" / "plots" / figure), 1000u) << figure;
  }
  EXPECT_TRUE(leftovers().empty()) << ::testing::PrintToString(leftovers());
}

}  // namespace
