// The gainsched command line, run as a user would: output, files and exit statuses.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr
};

CommandResult run(const std::string& arguments) {
  const std::string command = std::string(GAINSCHED_CLI) + " " + arguments + " 2>&1";
  CommandResult result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe)) result.output += buffer.data();
  const int status = ::pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

const std::string kExample = std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/static_pid.yaml";

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = fs::temp_directory_path() /
           ("gainsched-cli-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(out_);
  }
  void TearDown() override { fs::remove_all(out_); }
  std::string write(const std::string& name, const std::string& text) {
    fs::create_directories(out_);
    const fs::path file = out_ / name;
    std::ofstream(file) << text;
    return file.string();
  }
  fs::path out_;
};

TEST_F(CliTest, SimulateStaticPidReproducesTheReferenceTotal) {
  const CommandResult r = run("simulate " + kExample + " --noise off --out " + out_.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("total cost 1.86399"));
  ASSERT_TRUE(fs::exists(out_ / "trajectory.csv"));
  std::ifstream summary_file(out_ / "summary.json");
  const auto summary = nlohmann::json::parse(summary_file);
  EXPECT_NEAR(summary["total_cost"].get<double>(), 1.8639925169441969, 1.8639925169441969 * 1e-6);
  EXPECT_NEAR(summary["scenarios"]["test"]["reward"].get<double>(), -1.8639925169441969, 1e-5);
  EXPECT_EQ(summary["noise"], false);
  std::ifstream trajectory(out_ / "trajectory.csv");
  std::string header;
  std::getline(trajectory, header);
  EXPECT_EQ(header,
            "sub_episode,step,time,Cb_sp,V_sp,Tc,Fin,Ca,Cb,Cc,T,V,Caf,kp_Cb,tau_i_Cb,tau_d_Cb,"
            "kp_V,tau_i_V,tau_d_V,cost");
  int rows = 0;
  for (std::string line; std::getline(trajectory, line);) ++rows;
  EXPECT_EQ(rows, 119);
}

TEST_F(CliTest, NoisyRunsDependOnTheSeedOnly) {
  const CommandResult a = run("simulate " + kExample + " --seed 3 --out " + (out_ / "a").string());
  const CommandResult b = run("simulate " + kExample + " --seed 3 --out " + (out_ / "b").string());
  const CommandResult c = run("simulate " + kExample + " --seed 4 --out " + (out_ / "c").string());
  ASSERT_EQ(a.status, 0) << a.output;
  const auto total = [](const CommandResult& r) { return r.output.substr(0, r.output.find("results in")); };
  EXPECT_EQ(total(a), total(b));
  EXPECT_NE(total(a), total(c));
  EXPECT_THAT(a.output, HasSubstr("noise on, seed 3"));
}

TEST_F(CliTest, RefusesToOverwriteResultsUnlessForced) {
  ASSERT_EQ(run("simulate " + kExample + " --noise off --out " + out_.string()).status, 0);
  const CommandResult again = run("simulate " + kExample + " --noise off --out " + out_.string());
  EXPECT_EQ(again.status, 2);
  EXPECT_THAT(again.output, HasSubstr("already exists: choose another --out or pass --force"));
  EXPECT_EQ(run("simulate " + kExample + " --noise off --force --out " + out_.string()).status, 0);
}

TEST_F(CliTest, ValidateAcceptsTheExample) {
  const CommandResult r = run("validate " + kExample);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("valid (6 scenario(s), 1 controller(s), plant 'cstr')"));
}

TEST_F(CliTest, BadInputExitsWithStatusTwoAndNamesTheLine) {
  const std::string file = write("bad.yaml", "preset: paper\nloop:\n  dt: -1\n");
  const CommandResult r = run("validate " + file);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr(file + ":3:7: loop.dt: expected a positive time step, found -1"));
}

TEST_F(CliTest, UnknownScenarioAndOptionsAreBadInput) {
  CommandResult r = run("simulate " + kExample + " --scenario nope --out " + out_.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("no scenario named 'nope'"));
  EXPECT_FALSE(fs::exists(out_)) << "a refused run must not leave an output folder";
  r = run("simulate " + kExample + " --noise maybe");
  EXPECT_EQ(r.status, 2);
  r = run("simulate " + kExample + " --seed -3");
  EXPECT_EQ(r.status, 2);
  r = run("frobnicate");
  EXPECT_EQ(r.status, 2);
}

TEST_F(CliTest, FailedRunExitsWithStatusOne) {
  // max_steps: 1 cannot cover a control interval: the integration fails at run time.
  const std::string file = write("stiff.yaml", "preset: paper\nintegrator: {method: cvode_bdf, max_steps: 1}\n"
                                               "controllers:\n  p:\n    plugin: pid\n"
                                               "    settings:\n      loops: [{measured: V, input: "
                                               "Fin, kp: 0.5, tau_i: 1, tau_d: 0.1, bounds: {kp: "
                                               "[0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}]\n");
  const CommandResult r = run("simulate " + file + " --noise off --out " + (out_ / "o").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("scenario 'training', sub-episode 0, step 0"));
  EXPECT_THAT(r.output, HasSubstr("cvode_bdf"));
}

TEST_F(CliTest, TrainThenEvaluateThePolicy) {
  const std::string file = write("train.yaml", R"(preset: paper
controllers:
  pid:
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
        - {measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08,
           bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
    training:
      optimizer: random_search
      settings: {batch_size: 4}
      scenarios: training
      evaluations: 8
      noise: false
)");
  const CommandResult trained = run("train " + file + " --threads 2 --seed 5 --out " + (out_ / "t").string());
  ASSERT_EQ(trained.status, 0) << trained.output;
  EXPECT_THAT(trained.output, HasSubstr("training 'pid' with random_search on training"));
  EXPECT_THAT(trained.output, HasSubstr("evaluations      8/8"));
  EXPECT_THAT(trained.output, HasSubstr("after 8 evaluations"));
  std::ifstream policy_file(out_ / "t" / "policy.json");
  const auto policy = nlohmann::json::parse(policy_file);
  const double best = policy["gainsched"]["best_cost"].get<double>();
  EXPECT_EQ(policy["gainsched"]["seed"], 5);
  EXPECT_TRUE(policy["parameters"].contains("Cb.kp"));
  std::ifstream curve(out_ / "t" / "learning_curve.csv");
  std::string header;
  std::getline(curve, header);
  EXPECT_EQ(header, "batch,evaluations,best,batch_best,batch_median,seconds");

  // The policy's noise-free training return is the cost training reported for it.
  const CommandResult evaluated =
      run("evaluate " + file + " --controller pid --policy " + (out_ / "t" / "policy.json").string() +
          " --scenario training --noise off --reps 2 --out " + (out_ / "e").string());
  ASSERT_EQ(evaluated.status, 0) << evaluated.output;
  std::ifstream summary_file(out_ / "e" / "summary.json");
  const auto summary = nlohmann::json::parse(summary_file);
  EXPECT_DOUBLE_EQ(summary["reward_mean"].get<double>(), -best);
  EXPECT_EQ(summary["reward_std"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(out_ / "e" / "trajectory.csv"));

  const CommandResult bad = run("evaluate " + file + " --controller pid --policy " + file);
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.output, HasSubstr("not valid JSON"));
}

TEST_F(CliTest, RunComparesControllersOverSeeds) {
  const std::string file = write("study.yaml", R"(preset: paper
controllers:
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
      settings: {batch_size: 4}
      scenarios: training
      evaluations: 8
      budgets:
        tiny: {evaluations: 4}
  reference:
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
        - {measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08,
           bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
run:
  test_scenarios: [test, test_high_op]
  seeds: 3
  reps: 2
)");
  const fs::path out = out_ / "study";
  const CommandResult r = run("run " + file + " --budget tiny --seeds 2 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("| controller | test | test_high_op |"));
  EXPECT_THAT(r.output, HasSubstr("tuned: seed 1 (2/2) trained with random_search"));
  EXPECT_THAT(r.output, HasSubstr("reference: fixed parameters"));
  for (const char* f : {"summary.json", "summary.md", "learning_curves.csv", "experiment.yaml",
                        "trajectories/tuned__test.csv", "trajectories/reference__test_high_op.csv",
                        "policies/tuned/seed1/policy.json", "policies/reference/seed0/policy.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  std::ifstream summary_file(out / "summary.json");
  const auto summary = nlohmann::json::parse(summary_file);
  EXPECT_EQ(summary["seeds"], 2);
  EXPECT_EQ(summary["budget"], "tiny");
  EXPECT_EQ(summary["test_reward"]["tuned"]["test"]["per_seed"].size(), 2u);
  // The fixed controller is the reference's static PID: its noisy test reward is near -1.86.
  const double fixed = summary["test_reward"]["reference"]["test"]["median"].get<double>();
  EXPECT_NEAR(fixed, -1.864, 0.05);
  EXPECT_EQ(summary["training"].size(), 2u);

  const CommandResult again = run("run " + file + " --budget tiny --out " + out.string());
  EXPECT_EQ(again.status, 2);
  EXPECT_THAT(again.output, HasSubstr("already exists"));
  const CommandResult no_budget = run("run " + file + " --budget huge --out " + (out_ / "x").string());
  EXPECT_EQ(no_budget.status, 2);
  EXPECT_THAT(no_budget.output, HasSubstr("no budget named 'huge'"));
  EXPECT_FALSE(fs::exists(out_ / "x"));
}

TEST_F(CliTest, PluginsListsTheShippedPlugins) {
  const CommandResult r = run("plugins");
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.output, HasSubstr("plant       cstr"));
  EXPECT_THAT(r.output, HasSubstr("controller  pid"));
  EXPECT_THAT(r.output, HasSubstr("optimizer   random_search"));
  EXPECT_THAT(r.output, HasSubstr("gainsched-plant-cstr.so"));
}

}  // namespace
