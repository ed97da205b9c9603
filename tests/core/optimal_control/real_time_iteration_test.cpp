// The real-time iteration (real_time_iteration.hpp) on a linear plant with the loop's quadratic
// cost, where one Gauss-Newton step solves the shooting problem exactly: its plan must equal
// Ipopt's converged one (ShootingSolver, the same problem), from any plan, without and with
// active input bounds, before and after a shift, and when the setpoint changes between the
// preparation and the feedback.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string_view>
#include <vector>

#include "gainsched/error.hpp"
#include "gainsched/optimal_control/real_time_iteration.hpp"
#include "gainsched/optimal_control/shooting_solver.hpp"
#include "gainsched/plant.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

// A damped oscillator driven by one bounded input: x1' = x2, x2' = -x1 - 0.4 x2 + u, |u| <= 1.
class Oscillator final : public Plant {
 public:
  Oscillator() {
    declare_state({.name = "position", .unit = "m", .description = ""});
    declare_state({.name = "velocity", .unit = "m/s", .description = ""});
    declare_input({.name = "force", .unit = "N", .description = "", .lower = -1.0, .upper = 1.0});
  }
  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = x[1];
    dxdt[1] = -x[0] - 0.4 * x[1] + held.inputs[0];
  }
  std::string_view time_unit() const override { return "s"; }
};

ShootingSettings settings(std::size_t horizon) {
  ShootingSettings s;
  s.horizon = horizon;
  s.dt = 0.25;
  s.controlled_states = {0, 1};
  s.setpoint_error = {1.0, 0.1};
  s.input_change = {0.05};
  s.terminal_weight = 3.0;
  s.integrator = {IntegrationMethod::dopri5, 1e-12, 1e-12, 50000};
  s.tolerance = 1e-12;
  return s;
}

struct Problem {
  std::vector<double> x0{0.3, -0.2};
  double u_previous = 0.1;
  double setpoint = 0.6;
};

template <class Solver>
void write(Solver& solver, const Problem& p) {
  std::copy(p.x0.begin(), p.x0.end(), solver.initial_state().begin());
  solver.previous_inputs()[0] = p.u_previous;
  for (std::size_t j = 0; j < solver.horizon(); ++j) {
    solver.setpoints()[2 * j] = p.setpoint;
    solver.setpoints()[2 * j + 1] = 0.0;
  }
}

// Ipopt's converged plan of the same problem.
std::vector<double> converged_inputs(const Oscillator& plant, const Problem& p,
                                     std::size_t horizon) {
  ShootingSolver solver(plant, settings(horizon));
  write(solver, p);
  solver.guess_constant();
  const SolveOutcome outcome = solver.solve();
  EXPECT_EQ(outcome.status, SolveStatus::solved) << outcome.message;
  return {solver.inputs().begin(), solver.inputs().end()};
}

std::size_t at_bounds(const std::vector<double>& u) {
  return static_cast<std::size_t>(
      std::count_if(u.begin(), u.end(), [](double v) { return std::abs(v) > 1.0 - 1e-9; }));
}

void expect_near(std::span<const double> actual, const std::vector<double>& expected,
                 double tolerance) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t j = 0; j < expected.size(); ++j)
    EXPECT_NEAR(actual[j], expected[j], tolerance) << "u_" << j;
}

TEST(RealTimeIterationLinear, OneStepFromAConstantPlanIsTheUnconstrainedOptimum) {
  const Oscillator plant;
  const Problem p{{0.2, 0.05}, 0.25, 0.3};
  const std::vector<double> expected = converged_inputs(plant, p, 15);
  ASSERT_EQ(at_bounds(expected), 0u) << "the test means no active bound";
  RealTimeIteration rti(plant, settings(15));
  write(rti, p);
  rti.guess_constant();
  rti.prepare();
  const RealTimeFeedback result = rti.feedback();
  EXPECT_EQ(result.qp_status, StagewiseQpStatus::solved);
  EXPECT_FALSE(result.refactorised);
  expect_near(rti.inputs(), expected, 1e-7);
}

// Multiple shooting: a plan whose states do not follow its inputs has gaps c_k, which the
// linear model closes in the one step.
TEST(RealTimeIterationLinear, OneStepFromAPlanWithGapsIsTheOptimumToo) {
  const Oscillator plant;
  const Problem p;
  const std::vector<double> expected = converged_inputs(plant, p, 15);
  RealTimeIteration rti(plant, settings(15));
  write(rti, p);
  rti.guess_constant();
  for (std::size_t j = 0; j < 15; ++j) {
    rti.inputs()[j] = 0.5 * std::sin(static_cast<double>(j));
    rti.states()[2 * j] = 0.1 * static_cast<double>(j);
    rti.states()[2 * j + 1] = -0.3;
  }
  rti.linearisation_state()[0] = -0.5;  // xbar_0 away from x_0: dx_0 carries the difference
  rti.prepare();
  rti.feedback();
  expect_near(rti.inputs(), expected, 1e-7);
  // x_1 of the plan is the model's: the gap of interval 0 is closed.
  ShootingSolver solver(plant, settings(15));
  write(solver, p);
  solver.guess_constant();
  ASSERT_EQ(solver.solve().status, SolveStatus::solved);
  EXPECT_NEAR(rti.states()[0], solver.states()[0], 1e-7);
  EXPECT_NEAR(rti.states()[1], solver.states()[1], 1e-7);
}

TEST(RealTimeIterationLinear, WithActiveInputBoundsOneStepIsTheConstrainedOptimum) {
  const Oscillator plant;
  Problem p;
  p.setpoint = 4.0;  // needs u = 4 at steady state: the bound 1 holds the moves back
  p.x0 = {-0.5, 0.0};
  const std::vector<double> expected = converged_inputs(plant, p, 12);
  ASSERT_GE(at_bounds(expected), 3u) << "the test means active bounds";
  RealTimeIteration rti(plant, settings(12));
  write(rti, p);
  rti.guess_constant();
  rti.prepare();
  const RealTimeFeedback result = rti.feedback();
  EXPECT_EQ(result.qp_status, StagewiseQpStatus::solved);
  expect_near(rti.inputs(), expected, 1e-7);
  for (const double u : rti.inputs()) {
    EXPECT_LE(u, 1.0);
    EXPECT_GE(u, -1.0);
  }
}

// The real-time split: the next problem prepared on the shifted plan before its measurement, a
// state off the prediction and a setpoint step arriving at the feedback.
TEST(RealTimeIterationLinear, AfterAShiftTheFeedbackOnANewStateAndSetpointIsTheOptimum) {
  const Oscillator plant;
  Problem p;
  RealTimeIteration rti(plant, settings(10));
  write(rti, p);
  rti.guess_constant();
  rti.prepare();
  rti.feedback();
  rti.previous_inputs()[0] = rti.inputs()[0];
  rti.start_time() += 0.25;
  rti.shift();
  rti.prepare();
  Problem next;
  next.x0 = {rti.linearisation_state()[0] + 0.05, rti.linearisation_state()[1] - 0.02};
  next.u_previous = rti.previous_inputs()[0];
  next.setpoint = -0.4;
  write(rti, next);
  const RealTimeFeedback result = rti.feedback();
  EXPECT_TRUE(result.refactorised);
  expect_near(rti.inputs(), converged_inputs(plant, next, 10), 1e-7);
}

TEST(RealTimeIterationSettings, RefusesAShortControlHorizonAndStateBounds) {
  const Oscillator plant;
  ShootingSettings s = settings(10);
  s.control_horizon = 4;
  EXPECT_THAT([&] { RealTimeIteration rti(plant, s); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("control horizon equal")));
  s = settings(10);
  s.state_bounds = true;
  EXPECT_THAT([&] { RealTimeIteration rti(plant, s); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("state_bounds")));
}

TEST(RealTimeIterationSettings, AFeedbackWithoutAPreparationIsAnError) {
  const Oscillator plant;
  RealTimeIteration rti(plant, settings(5));
  rti.guess_constant();
  EXPECT_THROW(rti.feedback(), Error);
}

}  // namespace
}  // namespace gs
