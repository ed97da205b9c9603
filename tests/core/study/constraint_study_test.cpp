// A study's violations (policy_evaluation.cpp, study_report.cpp): measured in every test
// rollout, the same bit for bit on 1 and 2 threads, and reported in summary.json and summary.md.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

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

fs::path scratch() {
  return testing::study_scratch("gs_constraint_study");
}

std::unique_ptr<Experiment> limited() {
  return testing::limited_static_pid(scratch());
}

StudyResult study_on(const Experiment& experiment, std::size_t threads) {
  StudyPlan plan;
  plan.controllers = {"static_pid"};
  plan.test_scenarios = {"up", "down"};
  plan.seeds = 1;
  plan.reps = 3;
  plan.noise = true;
  plan.seed = 5;
  return run_study(experiment, plan, threads, [](const std::string&) {});
}

TEST(ConstraintStudy, ViolationsAreTheSameOnOneAndTwoThreadsAndReported) {
  const auto experiment = limited();
  const StudyResult one = study_on(*experiment, 1);
  const StudyResult two = study_on(*experiment, 2);
  ASSERT_EQ(one.evaluations.size(), 2u);
  ASSERT_EQ(two.evaluations.size(), 2u);
  std::size_t violated = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    const StudyEvaluation& a = one.evaluations[i];
    const StudyEvaluation& b = two.evaluations[i];
    ASSERT_EQ(a.violations.size(), 3u);  // one per rep
    ASSERT_EQ(a.violations[0].size(), 2u);
    EXPECT_EQ(a.violations, b.violations);
    EXPECT_EQ(a.rewards, b.rewards);
    EXPECT_EQ(a.first_rollout.values(), b.first_rollout.values());
    for (const auto& rep : a.violations)
      violated += rep[1].rate.steps_violated;
  }
  EXPECT_GT(violated, 0u);  // the PID moves Tc by more than 1 per step

  const fs::path out = scratch() / "out";
  fs::create_directories(out);
  write_study(*experiment, one, out, [](const std::string&) {});
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  const nlohmann::json& tc = summary["constraint_violations"]["static_pid"]["up"][1];
  EXPECT_EQ(tc["variable"], "Tc");
  EXPECT_EQ(tc["rollouts"], 3);
  EXPECT_EQ(tc["hard"], false);
  EXPECT_TRUE(tc["rate"]["steps_violated"].contains("median"));
  std::stringstream markdown;
  markdown << std::ifstream(out / "summary.md").rdbuf();
  EXPECT_THAT(markdown.str(),
              ::testing::HasSubstr("| static_pid | up | Tc (soft) | \\|move\\| <= 1 |"));
  EXPECT_THAT(markdown.str(), ::testing::HasSubstr("| static_pid | down | Cb | <= 0.6 | 0 of 3 |"));
  fs::remove_all(scratch());
}

}  // namespace
}  // namespace gs
