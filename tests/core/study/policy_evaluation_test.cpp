// The evaluation half of a study (core/src/study/policy_evaluation.cpp) split over threads: the
// (policy, scenario) pairs and their noisy rollouts run on a thread pool, and the result is the
// same, bit for bit, whatever the number of threads. scripts/test.sh --tsan runs it under
// ThreadSanitizer.

#include <gtest/gtest.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/study/study.hpp"

namespace gs {
namespace {

// The paper's static PID (no training section, so one fixed policy whatever the seeds: the study
// is all evaluation) on the three noisy test scenarios: 3 (policy, scenario) pairs of 4 rollouts.
StudyResult evaluate_on(std::size_t threads) {
  const auto experiment =
      Experiment::load(std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/static_pid.yaml");
  StudyPlan plan;
  plan.controllers = {"static_pid"};
  plan.test_scenarios = {"test", "test_disturbance", "test_high_op"};
  plan.seeds = 3;
  plan.reps = 4;
  plan.noise = true;
  plan.seed = 5;
  return run_study(*experiment, plan, threads, [](const std::string&) {});
}

TEST(PolicyEvaluation, ThreadsShareTheRolloutsAndChangeNoResult) {
  const StudyResult one = evaluate_on(1);
  const StudyResult three = evaluate_on(3);
  ASSERT_EQ(one.evaluations.size(), 3u);
  ASSERT_EQ(three.evaluations.size(), one.evaluations.size());
  for (std::size_t i = 0; i < one.evaluations.size(); ++i) {
    const StudyEvaluation& a = one.evaluations[i];
    const StudyEvaluation& b = three.evaluations[i];
    SCOPED_TRACE(a.controller + " seed " + std::to_string(a.seed_index) + " on " + a.scenario);
    EXPECT_EQ(b.controller, a.controller);
    EXPECT_EQ(b.scenario, a.scenario);
    EXPECT_EQ(b.seed_index, a.seed_index);
    ASSERT_EQ(a.rewards.size(), 4u);
    EXPECT_EQ(b.rewards, a.rewards);
    EXPECT_EQ(b.first_rollout.values(), a.first_rollout.values());
    EXPECT_EQ(a.failed_reps, 0u);
    // Noise on: the reps of a pair see different noise, so their rewards differ.
    EXPECT_NE(a.rewards[0], a.rewards[1]);
  }
}

}  // namespace
}  // namespace gs
