// The cstr_seborg plant: its steady states at Tc = 300 K, found here by bisection on the two
// algebraic balance equations (not by the plant's own code), and what the plant does there.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "plant_test_support.hpp"

namespace gs {
namespace {

// The textbook constants, written out again so the test does not trust the plant's defaults.
constexpr double q = 100.0, V = 100.0, rho_c = 1000.0 * 0.239, minus_dH = 5e4, E = 8750.0,
                 k0 = 7.2e10, UA = 5e4, Ti = 350.0, Caf = 1.0;

struct Point {
  double ca, temperature;
};

// The mass balance 0 = q/V (Caf - Ca) - k(T) Ca gives Ca(T); the energy balance is then one
// equation in T, whose roots are bracketed by sign changes on a 0.5 K grid and bisected.
double ca_at(double temperature) {
  return Caf / (1.0 + k0 * std::exp(-E / temperature) * V / q);
}
double energy_residual(double temperature, double tc) {
  const double rate = k0 * std::exp(-E / temperature) * ca_at(temperature);
  return q / V * (Ti - temperature) + minus_dH / rho_c * rate +
         UA / (rho_c * V) * (tc - temperature);
}
std::vector<Point> steady_states(double tc) {
  std::vector<Point> roots;
  for (double lo = 280.0; lo < 450.0; lo += 0.5) {
    double a = lo, b = lo + 0.5;
    if ((energy_residual(a, tc) > 0.0) == (energy_residual(b, tc) > 0.0))
      continue;
    for (int i = 0; i < 200 && b - a > 1e-12; ++i) {
      const double mid = 0.5 * (a + b);
      ((energy_residual(mid, tc) > 0.0) == (energy_residual(a, tc) > 0.0) ? a : b) = mid;
    }
    roots.push_back({ca_at(a), a});
  }
  return roots;
}

class CstrSeborgTest : public testing::PlantFixture {
 protected:
  CstrSeborgTest() : PlantFixture("cstr_seborg") {}
};

TEST_F(CstrSeborgTest, DeclaresItsVariables) {
  ASSERT_EQ(plant().state_count(), 2u);
  EXPECT_EQ(plant().states()[0].name, "Ca");
  EXPECT_EQ(plant().states()[1].name, "T");
  EXPECT_EQ(plant().default_initial_state(), (std::vector<double>{0.8, 330.0}));
  ASSERT_EQ(plant().input_count(), 1u);
  EXPECT_EQ(plant().inputs()[0].lower, 295.0);
  EXPECT_EQ(plant().inputs()[0].upper, 302.0);
  EXPECT_EQ(plant().nominal_inputs(), std::vector<double>{300.0});
  EXPECT_EQ(plant().disturbance_index("Ti"), 0u);
  EXPECT_EQ(plant().disturbance_index("Caf"), 1u);
  EXPECT_EQ(plant().nominal_disturbances(), (std::vector<double>{350.0, 1.0}));
  EXPECT_EQ(plant().parameter_count(), 8u);
  EXPECT_EQ(plant().default_parameters()[plant().parameter_index("k0")], 7.2e10);
  EXPECT_EQ(plant().default_parameters()[plant().parameter_index("dH")], -5e4);
}

TEST_F(CstrSeborgTest, HasTheThreeTextbookSteadyStatesAtTc300) {
  const auto roots = steady_states(300.0);
  ASSERT_EQ(roots.size(), 3u);
  // Literal values: the cold branch, the textbook (0.5, 350) point, the ignited branch.
  EXPECT_NEAR(roots[0].ca, 0.87725, 1e-5);
  EXPECT_NEAR(roots[0].temperature, 324.4754, 1e-4);
  EXPECT_NEAR(roots[1].ca, 0.49992, 1e-5);
  EXPECT_NEAR(roots[1].temperature, 350.0055, 1e-4);
  EXPECT_NEAR(roots[2].ca, 0.20876, 1e-5);
  EXPECT_NEAR(roots[2].temperature, 369.7049, 1e-4);
  for (const auto& root : roots) {
    SCOPED_TRACE(root.temperature);
    const auto dxdt = derivatives({root.ca, root.temperature});
    EXPECT_NEAR(dxdt[0], 0.0, 1e-10);  // mol/(L min)
    EXPECT_NEAR(dxdt[1], 0.0, 1e-7);   // K/min: the terms are O(100)
  }
}

TEST_F(CstrSeborgTest, OnlyTheColdSteadyStateIsStable) {
  const auto roots = steady_states(300.0);
  ASSERT_EQ(roots.size(), 3u);
  double trace[3], det[3];
  for (std::size_t i = 0; i < roots.size(); ++i) {
    std::vector<double> j(4);
    plant().jacobian(0.0, std::vector<double>{roots[i].ca, roots[i].temperature},
                     {inputs_, disturbances_, parameters_}, j);
    trace[i] = j[0] + j[3];
    det[i] = j[0] * j[3] - j[1] * j[2];
  }
  // Cold: both eigenvalues in the left half-plane.
  EXPECT_GT(det[0], 0.0);
  EXPECT_LT(trace[0], 0.0);
  // Middle (the textbook point): a saddle, one real positive eigenvalue.
  EXPECT_LT(det[1], 0.0);
  // Ignited: an unstable focus (complex eigenvalues with a positive real part), so the hot
  // branch at Tc = 300 K oscillates away from its steady state.
  EXPECT_GT(det[2], 0.0);
  EXPECT_GT(trace[2], 0.0);
  EXPECT_LT(trace[2] * trace[2], 4.0 * det[2]);
}

TEST_F(CstrSeborgTest, IntegrationFromTheColdSteadyStateStaysThere) {
  const Point cold = steady_states(300.0).front();
  integrate({cold.ca, cold.temperature}, 0.5, 60, [&](std::size_t k, const std::vector<double>& x) {
    EXPECT_NEAR(x[0], cold.ca, 1e-7) << "after step " << k;
    EXPECT_NEAR(x[1], cold.temperature, 1e-5) << "after step " << k;
  });
}

TEST_F(CstrSeborgTest, FromX0ThePlantSettlesOnTheColdBranchOfEveryInputInRange) {
  for (const double tc : {295.0, 300.0, 302.0}) {
    SCOPED_TRACE(tc);
    inputs_ = {tc};
    const auto roots = steady_states(tc);
    ASSERT_FALSE(roots.empty());
    const auto x = integrate(plant().default_initial_state(), 1.0, 60);
    EXPECT_NEAR(x[0], roots.front().ca, 1e-6);
    EXPECT_NEAR(x[1], roots.front().temperature, 1e-4);
  }
  EXPECT_NEAR(steady_states(295.0).front().ca, 0.92677, 1e-5);
  EXPECT_NEAR(steady_states(302.0).front().ca, 0.83479, 1e-5);
}

TEST_F(CstrSeborgTest, WithoutReactionBothBalancesAreFirstOrderLags) {
  parameters_[plant().parameter_index("k0")] = 0.0;
  // Ca -> Caf with time constant V/q = 1 min; T -> (q/V Ti + b Tc)/(q/V + b), b = UA/(rho C V).
  const double b = UA / (rho_c * V);
  const double t_inf = (q / V * Ti + b * 300.0) / (q / V + b);
  const double t_rate = q / V + b;
  integrate({0.2, 330.0}, 0.25, 20, [&](std::size_t k, const std::vector<double>& x) {
    const double t = 0.25 * static_cast<double>(k + 1);
    EXPECT_NEAR(x[0], Caf + (0.2 - Caf) * std::exp(-t), 1e-8);
    EXPECT_NEAR(x[1], t_inf + (330.0 - t_inf) * std::exp(-t_rate * t), 1e-6);
  });
}

TEST_F(CstrSeborgTest, AnalyticJacobianMatchesFiniteDifferences) {
  expect_jacobian_matches_differences(plant().default_initial_state());
  expect_jacobian_matches_differences({0.3, 362.0});
  inputs_ = {295.0};
  disturbances_ = {340.0, 1.3};
  expect_jacobian_matches_differences({0.95, 318.0});
}

}  // namespace
}  // namespace gs
