// The constraint penalty of training (constraint_penalty.cpp; docs/constraints.md, "Training"):
// its form against hand-computed values, every refusal with its exact message, weight 0 giving
// bitwise the training without a penalty, the count of violating evaluations, and a penalised
// training whose policy violates the limit less than the same seed's unpenalised one.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "experiment_error.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using gs::testing::error_of;

// The first-order lag (K = 2, tau = 0.5 s) stepped to 2.4 under a PI loop whose fastest
// tunings overshoot the hard limit x <= 2.5. `penalty`: the constraint_penalty entry, if any.
std::string experiment(const std::string& penalty,
                       const std::string& constraints = "{x: {max: 2.41}}") {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
integrator: {method: dopri5}
loop:
  dt: 0.1
  controlled: [x]
  constraints: )" +
         constraints + R"(
scenarios: {step: {steps: 30, setpoints: {x: 2.4}}}
controllers:
  pi:
    plugin: pid
    settings:
      loops: [{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0,
               bounds: {kp: [0, 10], tau_i: [0.05, 5], tau_d: [0, 0.01]}}]
    training:
      optimizer: random_search
      settings: {batch_size: 8}
      scenarios: [step]
      evaluations: 64
      noise: false
      seed: 3
)" + (penalty.empty() ? std::string() : "      constraint_penalty: " + penalty + "\n");
}

// The trained policy's violation of x <= 2.5 on the training scenario.
ViolationMetrics trained_violation(const Experiment& experiment, const TrainingOutcome& outcome) {
  ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(),
                  experiment.create_controller("pi"));
  loop.controller().set_parameters(outcome.best);
  return loop.run(experiment.scenario("step"), 0, false).violations.at(0).level;
}

TEST(ConstraintPenalty, LinearAndQuadraticOfEachLimitsIntegratedViolation) {
  const std::vector<Constraint> constraints{
      {.kind = ConstrainedKind::state, .name = "x", .max = 1.0, .hard = true},
      {.kind = ConstrainedKind::input, .name = "u", .max_rate = 0.5, .hard = false}};
  std::vector<ViolationSummary> summaries(2);
  summaries[0].level = {
      .steps_violated = 3, .largest_violation = 0.5, .integrated_violation = 0.25};
  summaries[1].rate = {.steps_violated = 1, .largest_violation = 2, .integrated_violation = 0.5};
  ConstraintPenalty penalty{.weight = 10.0};
  EXPECT_DOUBLE_EQ(constraint_penalty(penalty, constraints, summaries), 10.0 * (0.25 + 0.5));
  penalty.form = ConstraintPenalty::Form::quadratic;
  EXPECT_DOUBLE_EQ(constraint_penalty(penalty, constraints, summaries), 10.0 * (0.0625 + 0.25));
  // The failure cost once, for the hard limit on x, not for u's soft one.
  penalty.failure_cost = 100.0;
  EXPECT_DOUBLE_EQ(constraint_penalty(penalty, constraints, summaries),
                   10.0 * (0.0625 + 0.25) + 100.0);
  summaries[0] = {};
  EXPECT_DOUBLE_EQ(constraint_penalty(penalty, constraints, summaries), 10.0 * 0.25);
  const RolloutViolations soft = rollout_violations(constraints, summaries);
  EXPECT_TRUE(soft.any);
  EXPECT_FALSE(soft.hard);
  EXPECT_EQ(constraint_penalty(penalty, constraints, std::vector<ViolationSummary>(2)), 0.0);
}

TEST(ConstraintPenalty, BadSectionsAreRefusedWithTheirPlace) {
  EXPECT_EQ(error_of(experiment("{weight: -1}")),
            "bad.yaml:22:36: controllers.pi.training.constraint_penalty.weight: expected a "
            "non-negative weight, found -1");
  EXPECT_EQ(error_of(experiment("{weight: 1, failure_cost: -2}")),
            "bad.yaml:22:53: controllers.pi.training.constraint_penalty.failure_cost: expected a "
            "non-negative cost, found -2");
  EXPECT_EQ(error_of(experiment("{weight: 1, form: cubic}")),
            "bad.yaml:22:45: controllers.pi.training.constraint_penalty.form: expected one of "
            "linear, quadratic, found 'cubic'");
  EXPECT_EQ(error_of(experiment("{weight: .inf}")),
            "bad.yaml:22:36: controllers.pi.training.constraint_penalty.weight: expected a finite "
            "number, found '.inf'");
  EXPECT_EQ(error_of(experiment("{form: linear}")),
            "bad.yaml:22:27: controllers.pi.training.constraint_penalty: expected a weight (the "
            "cost of the integrated violation) or a failure_cost (the cost of a rollout that "
            "violated a hard limit), or both");
  EXPECT_EQ(error_of(experiment("{weight: 1, size: 2}")),
            "bad.yaml:22:39: controllers.pi.training.constraint_penalty.size: unknown key 'size' "
            "(valid keys: weight, form, failure_cost)");
  EXPECT_EQ(error_of(experiment("{weight: 1}", "{}")),
            "bad.yaml:22:27: controllers.pi.training.constraint_penalty: the training scenarios "
            "(step) declare no constraints to penalise (loop.constraints, or a scenario's "
            "constraints)");
}

TEST(ConstraintPenalty, WeightZeroTrainsBitwiseAsNoPenalty) {
  const auto none = Experiment::parse(experiment(""), "none.yaml");
  const auto zero = Experiment::parse(experiment("{weight: 0}"), "zero.yaml");
  const TrainingOutcome a = train(*none, "pi", none->training("pi", ""), 1);
  const TrainingOutcome b = train(*zero, "pi", zero->training("pi", ""), 2);
  EXPECT_EQ(a.best, b.best);  // bitwise
  EXPECT_EQ(a.best_cost, b.best_cost);
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (std::size_t i = 0; i < a.curve.size(); ++i) {
    EXPECT_EQ(a.curve[i].batch_best, b.curve[i].batch_best);
    EXPECT_EQ(a.curve[i].batch_median, b.curve[i].batch_median);
  }
  EXPECT_EQ(a.violating, b.violating);
}
TEST(ConstraintPenalty, PenalisedTrainingViolatesTheLimitLess) {
  const auto free = Experiment::parse(experiment(""), "free.yaml");
  const auto penalised =
      Experiment::parse(experiment("{weight: 1000, failure_cost: 10}"), "p.yaml");
  const TrainingOutcome a = train(*free, "pi", free->training("pi", ""), 2);
  const TrainingOutcome b = train(*penalised, "pi", penalised->training("pi", ""), 2);
  const ViolationMetrics without = trained_violation(*free, a);
  const ViolationMetrics with = trained_violation(*penalised, b);
  // The same seed samples the same candidates: 20 of the 64 cross x <= 2.41 in both runs.
  // Unpenalised, the best of them is one that does (4 steps); penalised, the best is one that
  // does not, at a higher tracking cost.
  EXPECT_EQ(a.evaluations, 64u);
  EXPECT_EQ(a.violating, (ViolatingEvaluations{20, 20}));
  EXPECT_EQ(b.violating, (ViolatingEvaluations{20, 20}));
  EXPECT_EQ(without.steps_violated, 4u);
  EXPECT_NEAR(without.integrated_violation, 0.004462131048947349, 1e-12);
  EXPECT_NEAR(without.largest_violation, 0.018026369176879165, 1e-12);
  EXPECT_NEAR(a.best_cost, 9.3658368516181785, 1e-9);
  EXPECT_EQ(with.steps_violated, 0u);
  EXPECT_EQ(with.integrated_violation, 0.0);
  EXPECT_NEAR(b.best_cost, 18.106177176046128, 1e-9);
  EXPECT_LT(with.integrated_violation, without.integrated_violation);
}

}  // namespace
}  // namespace gs
