// The nmpc controller's solve statistics (solves, failures by kind, solve times) in the
// summaries of `evaluate` and `run`, merged over rollouts, seeds and threads; and the merging
// rules themselves (gainsched/engine/loop/controller_statistics.hpp).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "gainsched/engine/loop/controller_statistics.hpp"
#include "gainsched/error.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// `fails` never gets past Ipopt's first iteration; `solves` converges at every step.
constexpr const char* kExperiment = R"(name: solve_statistics
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
integrator: {method: dopri5, rtol: 1.0e-10, atol: 1.0e-10}
loop:
  dt: 0.1
  controlled: [x]
  cost: {setpoint_error: {x: 1.0}, input_change: {u: 0.01}}
scenarios:
  a: {steps: 12, setpoints: {x: 4.0}}
  b: {steps: 8, setpoints: {x: -2.0}}
controllers:
  fails: {plugin: nmpc, settings: {horizon: 10, max_iterations: 1}}
  solves: {plugin: nmpc, settings: {horizon: 10}}
run: {test_scenarios: [a, b], reps: 3, noise: false}
)";

class SolveStatisticsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = gs::testing::fresh_test_folder("solve-statistics");
    std::ofstream(dir_ / "experiment.yaml") << kExperiment;
  }
  void TearDown() override { fs::remove_all(dir_); }
  testing::CommandResult cli(const std::string& arguments) const {
    return testing::run_shell(std::string(GAINSCHED_CLI) + " " + arguments + " " +
                              (dir_ / "experiment.yaml").string());
  }
  nlohmann::json summary(const std::string& folder) const {
    return nlohmann::json::parse(testing::read_text(dir_ / folder / "summary.json"));
  }
  fs::path dir_;
};

TEST_F(SolveStatisticsTest, EvaluateCountsTheForcedFailuresOfEveryRollout) {
  const auto result = cli("evaluate --controller fails --scenario a --reps 2 --noise off --out " +
                          (dir_ / "evaluate").string());
  ASSERT_EQ(result.status, 0) << result.output;
  const nlohmann::json statistics = summary("evaluate").at("controller_statistics");
  // 2 rollouts of 12 steps, one solve each, every one stopped by the iteration limit.
  EXPECT_EQ(statistics.at("solves"), 24);
  EXPECT_EQ(statistics.at("failures"), 24);
  EXPECT_EQ(statistics.at("iteration_limit"), 24);
  EXPECT_EQ(statistics.at("time_limit"), 0);
  EXPECT_EQ(statistics.at("solver_failed"), 0);
  const nlohmann::json& times = statistics.at("solve_time_ms");
  EXPECT_GT(times.at("median").get<double>(), 0.0);
  EXPECT_LE(times.at("median").get<double>(), times.at("p95").get<double>());
  EXPECT_LE(times.at("p95").get<double>(), times.at("max").get<double>());
}

TEST_F(SolveStatisticsTest, RunCountsFailuresPerControllerAndScenarioWhateverTheThreads) {
  nlohmann::json per_thread_count[2];
  for (const int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    const std::string out = "run" + std::to_string(threads);
    const auto result =
        cli("run --threads " + std::to_string(threads) + " --out " + (dir_ / out).string());
    ASSERT_EQ(result.status, 0) << result.output;
    nlohmann::json statistics = summary(out).at("controller_statistics");
    // 3 rollouts of 12 (a) and of 8 (b) steps.
    EXPECT_EQ(statistics["fails"]["a"]["solves"], 36);
    EXPECT_EQ(statistics["fails"]["a"]["iteration_limit"], 36);
    EXPECT_EQ(statistics["fails"]["a"]["failures"], 36);
    EXPECT_EQ(statistics["fails"]["b"]["failures"], 24);
    EXPECT_EQ(statistics["solves"]["a"]["solves"], 36);
    EXPECT_EQ(statistics["solves"]["a"]["failures"], 0);
    EXPECT_EQ(statistics["solves"]["b"]["failures"], 0);
    const std::string markdown = testing::read_text(dir_ / out / "summary.md");
    // The default `hessian: auto` adds its fallbacks: each failed Gauss-Newton solve fell back.
    EXPECT_THAT(markdown, HasSubstr("| controller | scenario | exact_fallbacks | failures | "
                                    "iteration_limit |"));
    EXPECT_THAT(markdown, HasSubstr("| fails | b | 24 | 24 | 24 |"));
    EXPECT_THAT(markdown, HasSubstr("| solves | a | 0 | 0 | 0 |"));
    // The counts (not the times) are the same on any number of threads.
    for (auto& [controller, scenarios] : statistics.items()) {
      for (auto& [scenario, values] : scenarios.items())
        values.erase("solve_time_ms");
    }
    per_thread_count[threads - 1] = statistics;
  }
  EXPECT_EQ(per_thread_count[0], per_thread_count[1]);
}

TEST(ControllerStatistics, CountsAddAndSamplesAppendInOrder) {
  nlohmann::json total = nlohmann::json::object();
  merge_statistics(total, {{"solves", 2}, {"times", {3.0, 1.0}}});
  merge_statistics(total, {{"solves", 3}, {"times", {2.0}}, {"extra", 1}});
  EXPECT_EQ(total, (nlohmann::json{{"solves", 5}, {"times", {3.0, 1.0, 2.0}}, {"extra", 1}}));
}

TEST(ControllerStatistics, SamplesAreSummarisedByNearestRankQuantiles) {
  nlohmann::json times = nlohmann::json::array();
  for (int v = 20; v >= 1; --v)
    times.push_back(static_cast<double>(v));
  const nlohmann::json summary = summarize_statistics({{"solves", 20}, {"times", times}});
  EXPECT_EQ(summary.at("solves"), 20);
  // Of 1..20: rank ceil(0.5 * 20) = 10, ceil(0.95 * 20) = 19, and 20.
  EXPECT_EQ(summary.at("times"), (nlohmann::json{{"median", 10.0}, {"p95", 19.0}, {"max", 20.0}}));
}

TEST(ControllerStatistics, RefusesToMergeACountWithASample) {
  nlohmann::json total{{"solves", 2}};
  try {
    merge_statistics(total, {{"solves", {1.0}}});
    FAIL() << "merged";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("controller statistics 'solves': cannot merge array into number"));
  }
}

}  // namespace
}  // namespace gs
