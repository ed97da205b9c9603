// The robustness statistics of a study over sampled plants (core/src/study/robustness.cpp) on
// a sample small enough to work out by hand.

#include <gtest/gtest.h>

#include "study/robustness.hpp"

namespace gs::detail {
namespace {

ViolationSummary summary(std::size_t level_steps, std::size_t rate_steps) {
  ViolationSummary s;
  s.level.steps_violated = level_steps;
  s.rate.steps_violated = rate_steps;
  return s;
}

// Controller "a" on "s": seed 0 has three rollouts that ended (one violated a level limit) and
// one that failed; seed 1 two that ended (one moved too fast). Controller "b" one rollout.
std::vector<StudyEvaluation> sample() {
  std::vector<StudyEvaluation> e(4);
  e[0].controller = "a";
  e[0].scenario = "s";
  e[0].rewards = {-3.0, -1.0, -2.0};
  e[0].reward_reps = {0, 2, 3};  // rollout 1 failed
  e[0].failed_reps = 1;
  e[0].violations = {{summary(0, 0)}, {summary(2, 0)}, {summary(0, 0)}};
  e[1].controller = "a";
  e[1].scenario = "other";
  e[1].rewards = {-100.0};
  e[1].reward_reps = {0};
  e[1].violations = {{summary(9, 9)}};
  e[2].controller = "a";
  e[2].seed_index = 1;
  e[2].scenario = "s";
  e[2].rewards = {-5.0, -4.0};
  e[2].reward_reps = {0, 1};
  e[2].violations = {{summary(0, 1)}, {summary(0, 0)}};
  e[3].controller = "b";
  e[3].scenario = "s";
  e[3].rewards = {-0.5};
  e[3].reward_reps = {0};
  e[3].violations = {{}};
  return e;
}

TEST(Robustness, QuantileInterpolatesBetweenOrderStatistics) {
  const std::vector<double> ten{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  EXPECT_DOUBLE_EQ(quantile_of_sorted(ten, 0.1), 1.9);
  EXPECT_DOUBLE_EQ(quantile_of_sorted(ten, 0.5), 5.5);
  EXPECT_EQ(quantile_of_sorted(ten, 0.0), 1.0);
  EXPECT_EQ(quantile_of_sorted(ten, 1.0), 10.0);
  EXPECT_EQ(quantile_of_sorted(std::vector<double>{7.0}, 0.1), 7.0);
  EXPECT_TRUE(std::isnan(quantile_of_sorted(std::vector<double>{}, 0.1)));
}

TEST(Robustness, OverEveryRolloutOfEverySeed) {
  const Robustness r = robustness_of(sample(), "a", "s");
  EXPECT_EQ(r.rollouts, 6u);
  EXPECT_EQ(r.failed, 1u);
  EXPECT_EQ(r.violated, 2u);
  // Rewards -5 -4 -3 -2 -1: p10 at h = 0.4, -5 + 0.4.
  EXPECT_EQ(r.median, -3.0);
  EXPECT_DOUBLE_EQ(r.p10, -4.6);
  EXPECT_EQ(r.worst, -5.0);
  EXPECT_DOUBLE_EQ(r.failed_share(), 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(r.violated_share(), 2.0 / 6.0);

  const Robustness none = robustness_of(sample(), "c", "s");
  EXPECT_EQ(none.rollouts, 0u);
  EXPECT_TRUE(std::isnan(none.median));
  EXPECT_TRUE(std::isnan(none.failed_share()));
}

TEST(Robustness, GapToTheBoundOfThePlantEachRolloutDrew) {
  // The bounds' rewards of the plants rollouts 0..3 drew; rollout 1's was not solved.
  const std::vector<double> bounds{-0.5, std::nan(""), -0.25, -1.5};
  // Seed 0: rollouts 0, 2, 3 give gaps -0.5 + 3, -0.25 + 1, -1.5 + 2; seed 1: rollout 0 gives
  // -0.5 + 5 and rollout 1 none.
  const DrawnBoundGap gap = drawn_bound_gap(sample(), "a", "s", bounds);
  EXPECT_EQ(gap.rollouts, 4u);
  EXPECT_EQ(gap.median, 0.5 * (0.75 + 2.5));
  EXPECT_EQ(gap.worst, 4.5);
  EXPECT_EQ(to_json(gap).dump(), R"({"median":1.625,"rollouts":4,"worst":4.5})");
}

TEST(Robustness, TableAndBoxPlotData) {
  StudyPlan plan;
  plan.controllers = {"a", "b"};
  plan.test_scenarios = {"s", "other"};
  nlohmann::json robustness;
  for (const char* c : {"a", "b"})
    robustness[c]["s"] = to_json(robustness_of(sample(), c, "s"));
  EXPECT_EQ(robustness["b"]["s"].dump(),
            R"({"failed":0,"failed_share":0.0,"median":-0.5,"p10":-0.5,"rollouts":1,)"
            R"("violated":0,"violated_share":0.0,"worst":-0.5})");
  EXPECT_EQ(robustness_table(plan, {"s"}, robustness),
            "| controller | scenario | rollouts | median | 10th percentile | worst | failed | "
            "violated a limit |\n|---|---|---|---|---|---|---|---|\n"
            "| a | s | 6 | -3 | -4.6 | -5 | 16.7 % | 33.3 % |\n"
            "| b | s | 1 | -0.5 | -0.5 | -0.5 | 0 % | 0 % |\n");
  EXPECT_EQ(cost_samples_csv(plan, sample(), "s"),
            "controller,index,seed,cost\n"
            "a,1,0,3\na,1,0,1\na,1,0,2\na,1,1,5\na,1,1,4\nb,2,0,0.5\n");
}

}  // namespace
}  // namespace gs::detail
