// The robustness report of a study (robustness.cpp, study_report.cpp, plots.cpp) end to end: a
// test scenario given Scenario::sampled_parameters gets the robustness table, summary.json's
// `robustness` entry and the box plot's data; the other scenarios, and a study with none
// sampled, are reported exactly as before. The distribution here has no spread (std 0 around
// the nominal UA), so every rollout's plant is the nominal one whether or not the loop draws.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/study/study.hpp"
#include "limited_static_pid.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;

StudyResult study_on(const Experiment& experiment) {
  StudyPlan plan;
  plan.controllers = {"static_pid"};
  plan.test_scenarios = {"up", "down"};
  plan.reps = 3;
  plan.seed = 5;
  return run_study(experiment, plan, 2, [](const std::string&) {});
}

std::string text_of(const fs::path& file) {
  std::stringstream text;
  text << std::ifstream(file).rdbuf();
  return text.str();
}

TEST(RobustnessStudy, OnlyTheSampledScenarioIsReportedOverItsDraws) {
  const fs::path dir = testing::study_scratch("gs_robustness_study");
  const auto experiment = testing::limited_static_pid(dir);
  const fs::path out = dir / "plain";
  fs::create_directories(out);
  write_study(*experiment, study_on(*experiment), out, [](const std::string&) {});
  EXPECT_FALSE(nlohmann::json::parse(std::ifstream(out / "summary.json")).contains("robustness"));
  EXPECT_THAT(text_of(out / "summary.md"), ::testing::Not(::testing::HasSubstr("Robustness")));

  // The Experiment's own scenario, which is not const: a test's stand-in for `parameters:`.
  Scenario& up = const_cast<Scenario&>(experiment->scenario("up"));
  ParameterDistribution ua;
  ua.name = "UA";
  ua.mean = 5e4;
  ua.std_dev = 0.0;
  for (std::size_t i = 0; i < experiment->plant().parameters().size(); ++i) {
    if (experiment->plant().parameters()[i].name == "UA")
      ua.index = i;
  }
  up.sampled_parameters = {ua};
  const StudyResult result = study_on(*experiment);
  const StudyEvaluation& e = result.evaluations.at(0);
  ASSERT_EQ(e.scenario, "up");
  ASSERT_EQ(e.rewards.size(), 3u);
  std::vector<double> sorted = e.rewards;
  std::sort(sorted.begin(), sorted.end());
  std::size_t violated = 0;
  for (const auto& rep : e.violations) {
    violated += std::any_of(rep.begin(), rep.end(), [](const ViolationSummary& s) {
      return s.level.steps_violated > 0 || s.rate.steps_violated > 0;
    });
  }
  EXPECT_GT(violated, 0u);  // the PID moves Tc by more than 1 per step

  const fs::path sampled = dir / "sampled";
  fs::create_directories(sampled);
  write_study(*experiment, result, sampled, [](const std::string&) {});
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(sampled / "summary.json"));
  ASSERT_TRUE(summary.contains("robustness"));
  const nlohmann::json& r = summary["robustness"]["static_pid"];
  EXPECT_FALSE(r.contains("down"));
  EXPECT_EQ(r["up"]["rollouts"], 3);
  EXPECT_EQ(r["up"]["failed"], 0);
  EXPECT_EQ(r["up"]["violated"], violated);
  EXPECT_EQ(r["up"]["median"].get<double>(), sorted[1]);
  EXPECT_EQ(r["up"]["worst"].get<double>(), sorted[0]);
  // h = (3 - 1) x 0.1 = 0.2.
  EXPECT_DOUBLE_EQ(r["up"]["p10"].get<double>(), sorted[0] + 0.2 * (sorted[1] - sorted[0]));
  EXPECT_THAT(text_of(sampled / "summary.md"),
              ::testing::HasSubstr("Robustness over the sampled plants"));
  EXPECT_THAT(text_of(sampled / "summary.md"), ::testing::HasSubstr("| static_pid | up | 3 |"));
  // The rest of the report as without the draws.
  const nlohmann::json plain = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  for (const char* key : {"test_reward", "constraint_violations", "metrics_median"})
    EXPECT_EQ(summary[key], plain[key]) << key;

  if (std::system("gnuplot --version > /dev/null 2>&1") == 0) {
    const std::string costs = text_of(sampled / "plots" / "data" / "costs__up.csv");
    EXPECT_EQ(std::count(costs.begin(), costs.end(), '\n'), 4);
    EXPECT_EQ(costs.rfind("controller,index,seed,cost\nstatic_pid,1,0,", 0), 0u);
    EXPECT_TRUE(fs::exists(sampled / "plots" / "robustness_up.png"));
    EXPECT_FALSE(fs::exists(sampled / "plots" / "data" / "costs__down.csv"));
  }
  up.sampled_parameters.clear();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gs
