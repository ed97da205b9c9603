// Declared constraints in the shooting problem (shooting_solver.hpp, docs/mpc.md#constraints), on
// the first_order plant x' = (K u - x) / tau (K = 2, tau = 0.5, dt = 0.1, u in [-10, 10]):
//   x_{k+1} = a x_k + b u_k,  a = exp(-dt / tau),  b = K (1 - a).
// A setpoint of 3 above a limit of 2 makes the limit bind at every node the plan reaches it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "first_order_nmpc.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/optimal_control/shooting_solver.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

constexpr double kDt = 0.1;
constexpr double kLimit = 2.0;
constexpr double kSetpoint = 3.0;
constexpr std::size_t kHorizon = 10;
const double kA = std::exp(-kDt / 0.5);
const double kB = 2.0 * (1.0 - kA);

std::unique_ptr<Experiment> first_order() {
  return Experiment::parse(testing::first_order_nmpc_experiment("", R"(scenarios:
  step: {steps: 10, setpoints: {x: 3.0}}
controllers:
  hold: {plugin: open_loop, settings: {inputs: {u: [0.0]}}}
)"),
                           "first_order.yaml");
}

Constraint state_max(double max, bool hard = true) {
  Constraint c;
  c.kind = ConstrainedKind::state;
  c.index = 0;
  c.name = "x";
  c.max = max;
  c.hard = hard;
  return c;
}

Constraint input_limit(std::optional<double> min, std::optional<double> max_rate) {
  Constraint c;
  c.kind = ConstrainedKind::input;
  c.index = 0;
  c.name = "u";
  c.min = min;
  c.max_rate = max_rate;
  return c;
}

ShootingSettings settings(std::vector<Constraint> constraints,
                          HardConstraints hard = HardConstraints::penalty) {
  ShootingSettings s;
  s.horizon = kHorizon;
  s.dt = kDt;
  s.controlled_states = {0};
  s.setpoint_error = {1.0};
  s.input_change = {0.01};
  s.integrator = {IntegrationMethod::dopri5, 1e-12, 1e-12, 50000};
  s.tolerance = 1e-10;
  s.constraints = std::move(constraints);
  s.hard_constraints = hard;
  return s;
}

struct Plan {
  SolveOutcome outcome;
  std::vector<double> inputs, states;
  std::size_t active_slacks = 0;
  double largest_slack = 0.0;
};

Plan solve(const Plant& plant, ShootingSettings s, double x0 = 0.0, double u_previous = 0.0) {
  ShootingSolver solver(plant, std::move(s));
  solver.parameters()[0] = 2.0;
  solver.parameters()[1] = 0.5;
  solver.initial_state()[0] = x0;
  solver.previous_inputs()[0] = u_previous;
  std::fill(solver.setpoints().begin(), solver.setpoints().end(), kSetpoint);
  solver.guess_constant();
  Plan plan;
  plan.outcome = solver.solve();
  plan.inputs.assign(solver.inputs().begin(), solver.inputs().end());
  plan.states.assign(solver.states().begin(), solver.states().end());
  plan.active_slacks = solver.active_slacks();
  plan.largest_slack = solver.largest_slack();
  return plan;
}

// The loop's cost of a plan on the exact discretisation, without any penalty.
double cost(const Plan& plan, double x0 = 0.0, double u_previous = 0.0) {
  double x = x0;
  double before = u_previous;
  double sum = 0.0;
  for (const double u : plan.inputs) {
    sum += 0.01 * (u - before) * (u - before);
    before = u;
    x = kA * x + kB * u;
    sum += (kSetpoint - x) * (kSetpoint - x);
  }
  return sum;
}

double largest_state(const Plan& plan) {
  return *std::max_element(plan.states.begin(), plan.states.end());
}

TEST(ShootingConstraints, UnconstrainedThePlanCrossesTheLimit) {
  const auto experiment = first_order();
  const Plan free = solve(experiment->plant(), settings({}));
  ASSERT_EQ(free.outcome.status, SolveStatus::solved) << free.outcome.message;
  EXPECT_GT(largest_state(free), 1.01 * kLimit);
  EXPECT_EQ(free.active_slacks, 0u);
}

TEST(ShootingConstraints, AHardLimitHoldsWithTheL1PenaltyAndCostsMore) {
  const auto experiment = first_order();
  const Plan free = solve(experiment->plant(), settings({}));
  for (const HardConstraints hard : {HardConstraints::penalty, HardConstraints::exact}) {
    SCOPED_TRACE(static_cast<int>(hard));
    const Plan held = solve(experiment->plant(), settings({state_max(kLimit)}, hard));
    ASSERT_EQ(held.outcome.status, SolveStatus::solved) << held.outcome.message;
    // The exact penalty: the limit is met to the solver's tolerance, no slack left.
    EXPECT_LT(largest_state(held), kLimit + 1e-6 * kLimit);
    EXPECT_GT(largest_state(held), kLimit - 1e-6) << "the limit binds";
    EXPECT_EQ(held.active_slacks, 0u);
    EXPECT_GT(cost(held), cost(free));
    // Held at the limit from where it first reaches it: x = 2 needs u = 1, at steady state.
    EXPECT_NEAR(held.inputs.back(), kLimit / 2.0, 1e-5);
  }
}

// From x0 = 3 with u >= 0 (an input level limit, a tighter bound), x_1 >= a 3 > 2: no plan meets
// the limit at the first node. The penalty takes a slack there and meets it later; the exact
// form has no feasible point.
TEST(ShootingConstraints, AnUnreachableLimitIsASlackWithThePenaltyAndInfeasibleWhenExact) {
  const auto experiment = first_order();
  const std::vector<Constraint> limits{state_max(kLimit), input_limit(0.0, std::nullopt)};
  const Plan penalised = solve(experiment->plant(), settings(limits), 3.0, 1.0);
  ASSERT_EQ(penalised.outcome.status, SolveStatus::solved) << penalised.outcome.message;
  EXPECT_GE(penalised.active_slacks, 1u);
  // Best possible at the first node is u_0 = 0: x_1 = 3 a.
  EXPECT_NEAR(penalised.states[0], 3.0 * kA, 1e-6);
  EXPECT_NEAR(penalised.largest_slack, 3.0 * kA - kLimit, 1e-6);
  for (const double u : penalised.inputs)
    EXPECT_GE(u, -1e-8);
  EXPECT_LT(*std::max_element(penalised.states.begin() + 2, penalised.states.end()), kLimit + 1e-6);

  const Plan exact = solve(experiment->plant(), settings(limits, HardConstraints::exact), 3.0, 1.0);
  EXPECT_NE(exact.outcome.status, SolveStatus::solved);
}

TEST(ShootingConstraints, ARateLimitBoundsEveryMoveFromThePreviousInput) {
  const auto experiment = first_order();
  const double rate = 0.5;
  const Plan limited =
      solve(experiment->plant(), settings({input_limit(std::nullopt, rate)}), 0.0, 0.2);
  ASSERT_EQ(limited.outcome.status, SolveStatus::solved) << limited.outcome.message;
  double before = 0.2;
  double largest = 0.0;
  for (const double u : limited.inputs) {
    largest = std::max(largest, std::abs(u - before));
    before = u;
  }
  EXPECT_LT(largest, rate + 1e-7);  // Ipopt relaxes every bound by 1e-8 relative
  EXPECT_GT(largest, rate - 1e-6) << "the rate limit binds";
  // Ramping at the limit from 0.2: u_0 = 0.7, u_1 = 1.2.
  EXPECT_NEAR(limited.inputs[0], 0.7, 1e-6);
  EXPECT_NEAR(limited.inputs[1], 1.2, 1e-6);
}

// A soft limit's penalty w (s + s^2) with a small w trades violation for tracking: the plan
// crosses the limit, by less than without it.
TEST(ShootingConstraints, ASoftLimitWithASmallPenaltyIsCrossedByLess) {
  const auto experiment = first_order();
  const Plan free = solve(experiment->plant(), settings({}));
  ShootingSettings s = settings({state_max(kLimit, false)});
  s.soft_constraint_penalty = 0.5;
  const Plan soft = solve(experiment->plant(), s);
  ASSERT_EQ(soft.outcome.status, SolveStatus::solved) << soft.outcome.message;
  EXPECT_GT(soft.active_slacks, 0u);
  EXPECT_GT(largest_state(soft), kLimit + 1e-3);
  EXPECT_LT(largest_state(soft), largest_state(free) - 1e-3);
  EXPECT_NEAR(soft.largest_slack, largest_state(soft) - kLimit, 1e-6);
}

TEST(ShootingConstraints, AnInputLimitOutsideThePlantsBoundsIsRefused) {
  const auto experiment = first_order();
  try {
    ShootingSolver solver(experiment->plant(), settings({input_limit(11.0, std::nullopt)}));
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("the limits of input 'u' leave no value within the plant's input "
                          "bounds"));
  }
}

TEST(ShootingConstraints, OutputConstraintsAreLeftOut) {
  const auto experiment = first_order();
  Constraint output = state_max(kLimit);
  output.kind = ConstrainedKind::output;
  output.index = 7;
  const Plan free = solve(experiment->plant(), settings({}));
  const Plan with_output = solve(experiment->plant(), settings({output}));
  EXPECT_EQ(with_output.inputs, free.inputs);
}

}  // namespace
}  // namespace gs
