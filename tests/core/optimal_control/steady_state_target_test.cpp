// The steady-state target and the LQR terminal weight (gainsched/optimal_control/
// steady_state_target.hpp), on plants whose steady states and Riccati solution have closed forms.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gainsched/optimal_control/steady_state_target.hpp"
#include "gainsched/plant.hpp"

namespace gs {
namespace {

// x' = -a x + b u: steady x = b u / a.
class LagPlant final : public Plant {
 public:
  LagPlant(double a, double b) : a_(a), b_(b) {
    declare_state({"x", "1", "the state", 0.0});
    declare_input({"u", "1", "the input", -1.0, 1.0, 0.0});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = -a_ * x[0] + b_ * held.inputs[0];
  }

 private:
  double a_, b_;
};

// x' = u exp(1 - u) - x: the steady map u exp(1 - u) has its maximum 1 at u = 1, and every
// setpoint in (0, 1) two steady states, one on each side.
class FoldPlant final : public Plant {
 public:
  FoldPlant() {
    declare_state({"x", "1", "the output", 0.0});
    declare_input({"u", "1", "the input", 0.0, 4.0, 0.5});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    const double u = held.inputs[0];
    dxdt[0] = u * std::exp(1.0 - u) - x[0];
  }
};

const std::vector<double> kNone;

SteadyStateTarget target(const Plant& plant, double x0, double u0, double r) {
  const SteadyStateTargetSolver solver(plant, {0}, {4.0});
  const std::vector<double> x{x0}, u{u0}, setpoint{r};
  const std::vector<double> lower{plant.inputs()[0].lower}, upper{plant.inputs()[0].upper};
  return solver.solve(x, u, setpoint, lower, upper, kNone, kNone);
}

TEST(SteadyStateTarget, AReachableSetpointIsMet) {
  const LagPlant plant(2.0, 3.0);
  const SteadyStateTarget t = target(plant, 0.0, 0.0, 0.9);
  EXPECT_TRUE(t.converged);
  EXPECT_TRUE(t.reachable);
  EXPECT_NEAR(t.state[0], 0.9, 1e-8);
  EXPECT_NEAR(t.inputs[0], 0.6, 1e-8);
  EXPECT_LT(t.distance, 1e-7);
}

TEST(SteadyStateTarget, AnUnreachableSetpointGetsTheNearestSteadyState) {
  // u <= 1 reaches x <= 1.5 only.
  const LagPlant plant(2.0, 3.0);
  const SteadyStateTarget t = target(plant, 0.0, 0.0, 2.0);
  EXPECT_TRUE(t.converged);
  EXPECT_FALSE(t.reachable);
  EXPECT_DOUBLE_EQ(t.inputs[0], 1.0);
  EXPECT_NEAR(t.state[0], 1.5, 1e-9);
  EXPECT_NEAR(t.distance, 2.0 * 0.5, 1e-8);  // sqrt(w) |x_s - r|
}

TEST(SteadyStateTarget, TheTargetStaysOnTheGuesssSideOfAMaximum) {
  const FoldPlant plant;
  // u exp(1 - u) = 0.8 at u = 0.471672 and u = 1.824388.
  const SteadyStateTarget rising = target(plant, 0.5, 0.3, 0.8);
  ASSERT_TRUE(rising.reachable);
  EXPECT_NEAR(rising.inputs[0], 0.471672, 1e-5);
  const SteadyStateTarget falling = target(plant, 0.5, 2.5, 0.8);
  ASSERT_TRUE(falling.reachable);
  EXPECT_NEAR(falling.inputs[0], 1.824388, 1e-5);
  // Above the maximum: the maximum itself is the nearest steady state.
  const SteadyStateTarget top = target(plant, 0.5, 0.3, 1.2);
  EXPECT_FALSE(top.reachable);
  EXPECT_NEAR(top.inputs[0], 1.0, 1e-4);
  EXPECT_NEAR(top.state[0], 1.0, 1e-8);
}

std::vector<SteadyStateTarget> candidates(const Plant& plant, double u0, double r) {
  const SteadyStateTargetSolver solver(plant, {0}, {4.0});
  const std::vector<double> x{0.5}, u{u0}, setpoint{r};
  const std::vector<double> lower{plant.inputs()[0].lower}, upper{plant.inputs()[0].upper};
  return solver.candidates(x, u, setpoint, lower, upper, kNone, kNone);
}

TEST(SteadyStateTarget, TheCandidatesAreOneSteadyStatePerBranchTheGuesssFirst) {
  const FoldPlant plant;
  // The roots of u exp(1 - u) = 0.8 (bisection to 1e-15).
  constexpr double kRising = 0.47167190974352174, kFalling = 1.8243883090329842;
  const std::vector<SteadyStateTarget> from_rising = candidates(plant, 0.3, 0.8);
  ASSERT_EQ(from_rising.size(), 2u);
  EXPECT_NEAR(from_rising[0].inputs[0], kRising, 1e-7);
  EXPECT_NEAR(from_rising[1].inputs[0], kFalling, 1e-7);
  // The first is solve()'s from the same guess, bit for bit.
  EXPECT_EQ(from_rising[0].inputs, target(plant, 0.5, 0.3, 0.8).inputs);
  const std::vector<SteadyStateTarget> from_falling = candidates(plant, 2.5, 0.8);
  ASSERT_EQ(from_falling.size(), 2u);
  EXPECT_NEAR(from_falling[0].inputs[0], kFalling, 1e-7);
  EXPECT_NEAR(from_falling[1].inputs[0], kRising, 1e-7);
  for (const auto& t : from_rising) {
    EXPECT_TRUE(t.reachable);
    EXPECT_NEAR(t.state[0], 0.8, 1e-8);
  }
  // One branch (a linear plant): one candidate, whatever the starts.
  const LagPlant lag(2.0, 3.0);
  const std::vector<SteadyStateTarget> one = candidates(lag, 0.0, 0.9);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0].inputs[0], 0.6, 1e-8);
  // Above the maximum: the maximum, the one nearest steady state, from every start.
  const std::vector<SteadyStateTarget> top = candidates(plant, 0.3, 1.2);
  ASSERT_EQ(top.size(), 1u);
  EXPECT_FALSE(top[0].reachable);
  EXPECT_NEAR(top[0].inputs[0], 1.0, 1e-4);
}

TEST(LqrTerminalWeight, IsTheScalarRiccatiSolution) {
  const double a = 2.0, b = 3.0, dt = 0.1, w = 4.0, r = 0.5;
  const LagPlant plant(a, b);
  const std::vector<double> x{0.9}, u{0.6}, weights{w}, input_weights{r};
  const std::vector<std::size_t> tracked{0};
  std::vector<double> p(1, 0.0);
  ASSERT_TRUE(
      lqr_terminal_weight(plant, x, u, kNone, kNone, dt, tracked, weights, input_weights, p));
  // x_{k+1} = A x_k + B u_k exactly; P solves B^2 P^2 + (r - w B^2 - A^2 r) P - w r = 0.
  const double A = std::exp(-a * dt), B = b * (1.0 - A) / a;
  const double c = r - w * B * B - A * A * r;
  const double expected = (-c + std::sqrt(c * c + 4.0 * B * B * w * r)) / (2.0 * B * B);
  EXPECT_NEAR(p[0], expected, 1e-10 * expected);
}

}  // namespace
}  // namespace gs
