// nmpc with the experiment's constraints (loop.constraints, docs/mpc.md#constraints) on the
// first_order plant (x' = (K u - x) / tau, K = 2, tau = 0.5, dt = 0.1, u in [-10, 10]): a
// setpoint of 3 above a limit of 2 on x makes the limit bind, noise off.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/error.hpp"
#include "gainsched/optimal_control/shooting_solver.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

constexpr double kLimit = 2.0;

std::string experiment_text(const std::string& constraints, const std::string& nmpc_settings,
                            double initial_x = 0.0) {
  return R"(
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}, initial_state: {x: )" +
         std::to_string(initial_x) + R"(}}
integrator: {method: dopri5, rtol: 1.0e-12, atol: 1.0e-12}
loop:
  dt: 0.1
  controlled: [x]
  cost: {setpoint_error: {x: 1.0}, input_change: {u: 0.01}}
  constraints: )" +
         constraints + R"(
scenarios:
  step: {steps: 15, setpoints: {x: 3.0}}
controllers:
  mpc: {plugin: nmpc, settings: )" +
         nmpc_settings + R"(}
)";
}

struct Rollout {
  Trajectory record;
  EpisodeResult result;
  nlohmann::json statistics;
  double largest_x = 0.0;
};

Rollout roll_out(const std::string& constraints, const std::string& settings = "{horizon: 10}",
                 double initial_x = 0.0) {
  const auto experiment =
      Experiment::parse(experiment_text(constraints, settings, initial_x), "limits.yaml");
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  experiment->create_controller("mpc"));
  Rollout rollout{Trajectory(loop.trajectory_columns()), {}, {}, 0.0};
  rollout.result = loop.run(experiment->scenario("step"), 0, false, &rollout.record);
  rollout.statistics = loop.controller().statistics();
  const std::size_t x = rollout.record.column("x");
  for (std::size_t k = 0; k < rollout.record.rows(); ++k)
    rollout.largest_x = std::max(rollout.largest_x, rollout.record.at(k, x));
  return rollout;
}

// The issue's test: noise off, the violation below 1e-6 of the limit where the unconstrained
// NMPC violates it by more than 1 %, at a cost no lower.
TEST(NmpcConstraints, AHardLimitHoldsWhereTheUnconstrainedNmpcCrossesIt) {
  const Rollout free = roll_out("{}");
  EXPECT_GT(free.largest_x, 1.01 * kLimit);
  EXPECT_FALSE(free.statistics.contains("slack_active_steps"))
      << "without constraints the statistics are what they were";
  for (const std::string hard : {"penalty", "exact"}) {
    SCOPED_TRACE(hard);
    const Rollout held =
        roll_out("{x: {max: 2.0}}", "{horizon: 10, hard_constraints: " + hard + "}");
    EXPECT_LT(held.largest_x - kLimit, 1e-6 * kLimit);
    EXPECT_GT(held.largest_x, kLimit - 1e-3) << "the limit binds";
    EXPECT_GE(held.result.total_cost, free.result.total_cost);
    EXPECT_EQ(held.statistics["failures"], 0);
    EXPECT_EQ(held.statistics["slack_active_steps"], 0);
  }
}

// From x = 3, past the limit, with u >= 0 the first prediction cannot be brought within it: the
// L1 penalty takes a slack (counted) and every solve succeeds; exact hard limits make those
// solves infeasible, and the failures are counted instead.
TEST(NmpcConstraints, AStatePastTheLimitIsASlackNotAFailure) {
  const std::string limits = "{x: {max: 2.0}, u: {min: 0.0}}";
  const Rollout penalised = roll_out(limits, "{horizon: 10}", 3.0);
  EXPECT_EQ(penalised.statistics["failures"], 0);
  EXPECT_GE(penalised.statistics["slack_active_steps"].get<int>(), 1);
  const Rollout exact = roll_out(limits, "{horizon: 10, hard_constraints: exact}", 3.0);
  EXPECT_GE(exact.statistics["failures"].get<int>(), 1);
}

TEST(NmpcConstraints, ARateLimitHoldsOnEveryCommandedMove) {
  const Rollout limited = roll_out("{u: {max_rate: 0.4}}");
  const std::size_t u = limited.record.column("u");
  double before = 0.0;  // the nominal input, u_{-1}
  double largest = 0.0;
  for (std::size_t k = 0; k < limited.record.rows(); ++k) {
    largest = std::max(largest, std::abs(limited.record.at(k, u) - before));
    before = limited.record.at(k, u);
  }
  EXPECT_LT(largest, 0.4 + 1e-7);  // Ipopt relaxes every bound by 1e-8 relative
  EXPECT_GT(largest, 0.4 - 1e-6) << "the rate limit binds";
}

TEST(NmpcConstraints, ASoftLimitIsCrossedByLessThanNoLimit) {
  const Rollout free = roll_out("{}");
  const Rollout soft =
      roll_out("{x: {max: 2.0, type: soft}}", "{horizon: 10, soft_constraint_penalty: 0.5}");
  EXPECT_GT(soft.largest_x, kLimit + 1e-3);
  EXPECT_LT(soft.largest_x, free.largest_x - 1e-3);
  EXPECT_GE(soft.statistics["slack_active_steps"].get<int>(), 1);
}

TEST(NmpcConstraints, RefusesANonPositivePenaltyAndAnUnknownForm) {
  try {
    roll_out("{x: {max: 2.0}}", "{constraint_penalty: 0}");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("controllers.mpc.settings.constraint_penalty"));
    EXPECT_THAT(e.what(), HasSubstr("expected a number > 0, got 0"));
  }
  try {
    roll_out("{x: {max: 2.0}}", "{hard_constraints: strict}");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("controllers.mpc.settings.hard_constraints"));
    EXPECT_THAT(e.what(), HasSubstr("expected penalty or exact, got 'strict'"));
  }
}

}  // namespace
}  // namespace gs
