// What plugins hand the engine is checked, and a violation is a PluginFailure naming the plugin:
// an optimizer's batches and best candidate, its evaluation count and budget, a controller's
// parameter box, signals and history depth, and exceptions from a plant or controller at run
// time, standard or not.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gainsched/crash_report.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

// dx/dt = (u - x) / 0.5 under a proportional controller; `plant_fault`, `controller_fault` and
// `optimizer_fault` choose what breaks (tests/support/plugins/misbehaving_*.cpp).
std::unique_ptr<Experiment> experiment(const std::string& plant_fault,
                                       const std::string& controller_fault,
                                       const std::string& optimizer_fault,
                                       const std::string& evaluations = "evaluations: 20") {
  return Experiment::parse(std::string("plugin_paths: [\"") + GAINSCHED_TEST_PLUGIN_DIR + R"("]
plant: {plugin: misbehaving, settings: {fault: )" +
                               plant_fault + R"(}}
integrator: {method: dopri5}
loop: {dt: 0.1, controlled: [x]}
scenarios: {s1: {steps: 10, setpoints: {x: 1.0}}}
controllers:
  p:
    plugin: misbehaving_controller
    settings: {fault: )" + controller_fault +
                               R"(}
    training: {optimizer: misbehaving, settings: {fault: )" +
                               optimizer_fault + "}, scenarios: [s1], " + evaluations + R"(}
)",
                           "contract.yaml");
}

// The PluginFailure a training ends with ("" if it ends well).
std::string training_failure(const std::string& optimizer_fault,
                             const std::string& controller_fault = "none",
                             const std::string& evaluations = "evaluations: 20") {
  const auto e = experiment("none", controller_fault, optimizer_fault, evaluations);
  try {
    train(*e, "p", e->training("p", ""), 1);
  } catch (const PluginFailure& failure) {
    return failure.what();
  }
  return "";
}

// The PluginFailure a recorded episode ends with ("" if it ends well).
std::string episode_failure(const std::string& plant_fault, const std::string& controller_fault) {
  const auto e = experiment(plant_fault, controller_fault, "none");
  try {
    ClosedLoop loop(e->plant(), e->loop(), e->integrator(), e->create_controller("p"));
    Trajectory trajectory(loop.trajectory_columns());
    loop.run(e->scenario("s1"), 0, false, &trajectory);
  } catch (const PluginFailure& failure) {
    return failure.what();
  }
  return "";
}

TEST(OptimizerContract, AWellBehavedOptimizerTrainsItsBudget) {
  const auto e = experiment("none", "none", "none");
  const TrainingOutcome outcome = train(*e, "p", e->training("p", ""), 1);
  EXPECT_EQ(outcome.evaluations, 20U);
  ASSERT_EQ(outcome.best.size(), 1U);
  EXPECT_GE(outcome.best[0], 0.0);
  EXPECT_LE(outcome.best[0], 5.0);
}

TEST(OptimizerContract, AnEmptyBestCandidateIsRefused) {
  EXPECT_EQ(training_failure("best_empty"),
            "optimizer plugin 'misbehaving': best_candidate() is of 0 values for 1 parameters");
}

TEST(OptimizerContract, ACandidateOutsideTheBoxIsRefusedBeforeItIsEvaluated) {
  const std::string failure = training_failure("ask_outside");
  EXPECT_THAT(failure,
              HasSubstr("optimizer plugin 'misbehaving': ask() returned a candidate whose kp = "));
  EXPECT_THAT(failure, HasSubstr(" lies outside the box [0, 5]"));
}

TEST(OptimizerContract, ANanCandidateIsRefused) {
  EXPECT_EQ(training_failure("ask_nan"),
            "optimizer plugin 'misbehaving': ask() returned a candidate whose kp is nan, expected "
            "a finite number");
}

TEST(OptimizerContract, ACandidateOfTheWrongSizeIsRefused) {
  EXPECT_EQ(training_failure("ask_wrong_size"),
            "optimizer plugin 'misbehaving': ask() returned a candidate of 2 values for 1 "
            "parameters");
}

TEST(OptimizerContract, AnEmptyBatchBeforeTheEndIsRefused) {
  EXPECT_EQ(training_failure("ask_empty"),
            "optimizer plugin 'misbehaving': ask() returned no candidates although finished() is "
            "false (after 0 evaluations)");
}

TEST(OptimizerContract, AnOptimizerThatNeverFinishesIsStoppedAtItsBudget) {
  EXPECT_EQ(training_failure("never_finish"),
            "optimizer plugin 'misbehaving': ask() returned 5 candidates with 0 evaluations left "
            "of the budget of 20; an optimizer never asks beyond its budget, and reports "
            "finished() once it is spent");
}

TEST(OptimizerContract, WithoutEvaluationsTheBudgetIsTheCap) {
  EXPECT_EQ(kMaxTrainingEvaluations, 10'000'000U);
  EXPECT_EQ(training_failure("show_budget", "none", "episodes: 1"),
            "optimizer plugin 'misbehaving' failed in start(): started with a budget of 10000000 "
            "evaluations");
}

TEST(OptimizerContract, AMiscountedEvaluationIsRefused) {
  EXPECT_EQ(training_failure("miscount"),
            "optimizer plugin 'misbehaving': evaluations() is 4 after 5 evaluations were told");
}

TEST(OptimizerContract, ANonStandardExceptionIsReportedWithThePluginName) {
  EXPECT_EQ(training_failure("throw_int"),
            "optimizer plugin 'misbehaving' threw a non-standard exception (not derived from "
            "std::exception) in tell()");
}

TEST(ControllerContract, AReversedParameterBoxIsRefused) {
  EXPECT_EQ(training_failure("none", "reversed_box"),
            "controller plugin 'misbehaving_controller': parameter_space(): bound 0 is [5, 0], "
            "expected finite lower <= upper");
}

TEST(ControllerContract, SignalsShorterThanTheirNamesAreRefused) {
  EXPECT_EQ(episode_failure("none", "short_signals"),
            "controller plugin 'misbehaving_controller': signals() returned 1 values in scenario "
            "'s1', sub-episode 0, step 0, but signal_names() names 4");
}

TEST(ControllerContract, SignalsLongerThanTheirNamesAreRefused) {
  EXPECT_EQ(episode_failure("none", "long_signals"),
            "controller plugin 'misbehaving_controller': signals() returned 2 values in scenario "
            "'s1', sub-episode 0, step 0, but signal_names() names 1");
}

TEST(ControllerContract, AHugeHistoryIsRefusedBeforeItIsAllocated) {
  EXPECT_EQ(episode_failure("none", "huge_history"),
            "controller plugin 'misbehaving_controller': history_depth() is 1000000000000, more "
            "than the 1000000 steps the closed loop keeps at most");
}

TEST(ControllerContract, ANonStandardExceptionNamesTheControllerAndTheStep) {
  EXPECT_EQ(episode_failure("none", "throw_int"),
            "controller plugin 'misbehaving_controller' threw a non-standard exception (not "
            "derived from std::exception) in scenario 's1', sub-episode 0, step 3");
}

TEST(PlantContract, AnExceptionFromTheDerivativesNamesThePlant) {
  EXPECT_EQ(episode_failure("throw", "none"),
            "plant plugin 'misbehaving' failed in scenario 's1', sub-episode 0, step 2: boom from "
            "derivatives");
}

TEST(PlantContract, ANonStandardExceptionNamesThePlant) {
  EXPECT_EQ(episode_failure("throw_int", "none"),
            "plant plugin 'misbehaving' threw a non-standard exception (not derived from "
            "std::exception) in scenario 's1', sub-episode 0, step 2");
}

TEST(PluginCallScope, MarksNestAndRestore) {
  EXPECT_EQ(current_plugin_call(), "");
  const PluginSite outer("plant plugin 'a'", "/x/gainsched-plant-a.so");
  const PluginSite inner("controller plugin 'b'", "");
  {
    const PluginCallScope outer_scope(outer, "derivatives()");
    EXPECT_EQ(current_plugin_call(), "plant plugin 'a' (/x/gainsched-plant-a.so)");
    {
      const PluginCallScope inner_scope(inner, "compute()");
      EXPECT_EQ(current_plugin_call(), "controller plugin 'b'");
    }
    EXPECT_EQ(current_plugin_call(), "plant plugin 'a' (/x/gainsched-plant-a.so)");
  }
  EXPECT_EQ(current_plugin_call(), "");
}

}  // namespace
}  // namespace gs
