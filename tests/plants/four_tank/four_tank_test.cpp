// The four_tank plant: its closed-form steady state, conservation of volume, the empty-tank rule
// and the steady-state RGA that makes h1 <- v2, h2 <- v1 the sensible pairing.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gainsched/engine/analysis/steady_state.hpp"
#include "plant_test_support.hpp"

namespace gs {
namespace {

// The constants, written out again so the test does not trust the plant's defaults.
constexpr double g = 9.81, gamma1 = 0.2, gamma2 = 0.2, k1 = 0.00085, k2 = 0.00095;
constexpr double a[4] = {0.0035, 0.0030, 0.0020, 0.0025};

// From the mass balances at rest: each tank's outflow a_i sqrt(2 g h_i) equals its inflow, so
// h_i = (inflow_i / a_i)^2 / (2 g).
std::vector<double> steady_levels(double v1, double v2) {
  const double pump1 = k1 * v1, pump2 = k2 * v2;
  const double out3 = (1.0 - gamma2) * pump2;
  const double out4 = (1.0 - gamma1) * pump1;
  const double inflow[4] = {gamma1 * pump1 + out3, gamma2 * pump2 + out4, out3, out4};
  std::vector<double> h(4);
  for (std::size_t i = 0; i < 4; ++i)
    h[i] = std::pow(inflow[i] / a[i], 2) / (2.0 * g);
  return h;
}

class FourTankTest : public testing::PlantFixture {
 protected:
  FourTankTest() : PlantFixture("four_tank") {}
};

TEST_F(FourTankTest, DeclaresItsVariables) {
  ASSERT_EQ(plant().state_count(), 4u);
  EXPECT_EQ(plant().states()[3].name, "h4");
  EXPECT_EQ(plant().default_initial_state(), (std::vector<double>{0.141, 0.112, 0.072, 0.42}));
  for (const auto& state : plant().states())
    EXPECT_EQ(state.lower, 0.0);
  ASSERT_EQ(plant().input_count(), 2u);
  for (const auto& input : plant().inputs()) {
    EXPECT_EQ(input.lower, 0.1);
    EXPECT_EQ(input.upper, 10.0);
  }
  EXPECT_EQ(plant().nominal_inputs(), (std::vector<double>{4.7, 6.6}));
  EXPECT_EQ(plant().disturbance_count(), 0u);
  EXPECT_EQ(plant().parameter_count(), 13u);
  EXPECT_EQ(plant().default_parameters()[plant().parameter_index("a3")], 0.0020);
  EXPECT_EQ(plant().default_parameters()[plant().parameter_index("A4")], 1.0);
}

TEST_F(FourTankTest, SettlesToTheClosedFormSteadyState) {
  const std::vector<double> expected = steady_levels(4.7, 6.6);
  // Literal values, so the closed form above is checked too.
  EXPECT_NEAR(expected[0], 0.14069, 1e-5);
  EXPECT_NEAR(expected[1], 0.11214, 1e-5);
  EXPECT_NEAR(expected[2], 0.32059, 1e-5);
  EXPECT_NEAR(expected[3], 0.08330, 1e-5);
  for (const double dhdt : derivatives(expected))
    EXPECT_NEAR(dhdt, 0.0, 1e-15);
  // The slowest linearised time constant is about 130 s: 8000 s is 60 of them.
  const auto h = integrate(plant().default_initial_state(), 100.0, 80);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(h[i], expected[i], 1e-7) << "h" << i + 1;
}

TEST_F(FourTankTest, VolumeChangesByInflowMinusOutflow) {
  // d/dt sum A_i h_i = k1 v1 + k2 v2 - a1 sqrt(2 g h1) - a2 sqrt(2 g h2): the upper tanks'
  // outflows stay inside the plant.
  parameters_[plant().parameter_index("A2")] = 0.5;
  parameters_[plant().parameter_index("A3")] = 2.0;
  const double area[4] = {1.0, 0.5, 2.0, 1.0};
  for (const auto& h : std::vector<std::vector<double>>{
           {0.141, 0.112, 0.072, 0.42}, {0.6, 0.0, 0.3, 0.01}, {0.02, 0.9, 0.0, 0.0}}) {
    for (const auto& v : std::vector<std::vector<double>>{{4.7, 6.6}, {0.1, 10.0}}) {
      inputs_ = v;
      const auto dhdt = derivatives(h);
      double dvolume = 0.0;
      for (std::size_t i = 0; i < 4; ++i)
        dvolume += area[i] * dhdt[i];
      const double net = k1 * v[0] + k2 * v[1] - a[0] * std::sqrt(2.0 * g * h[0]) -
                         a[1] * std::sqrt(2.0 * g * h[1]);
      EXPECT_NEAR(dvolume, net, 1e-16);
    }
  }
}

TEST_F(FourTankTest, AnEmptyTankHasNoOutflowAndDoesNotGoNegative) {
  inputs_ = {0.1, 0.1};
  // At and below zero the outflow is zero: each level rises at its inflow over its area.
  for (const double empty : {0.0, -1e-3}) {
    const auto dhdt = derivatives({empty, empty, empty, empty});
    EXPECT_DOUBLE_EQ(dhdt[0], gamma1 * k1 * 0.1);
    EXPECT_DOUBLE_EQ(dhdt[1], gamma2 * k2 * 0.1);
    EXPECT_DOUBLE_EQ(dhdt[2], (1.0 - gamma2) * k2 * 0.1);
    EXPECT_DOUBLE_EQ(dhdt[3], (1.0 - gamma1) * k1 * 0.1);
    std::vector<double> j(16, std::nan(""));
    plant().jacobian(0.0, std::vector<double>(4, empty), {inputs_, disturbances_, parameters_}, j);
    for (const double entry : j)
      EXPECT_EQ(entry, 0.0);
  }
  // Filling from empty at the smallest voltages, no level ever dips below zero.
  integrate(
      {0.0, 0.0, 0.0, 0.0}, 1.0, 200,
      [](std::size_t k, const std::vector<double>& h) {
        for (const double level : h)
          EXPECT_GE(level, 0.0) << "after step " << k;
      },
      IntegrationMethod::dp45, 1e-9);
}

TEST_F(FourTankTest, SteadyStateRgaFavoursTheCrossedPairing) {
  // lambda_11 = gamma1 gamma2 / (gamma1 + gamma2 - 1) for the pairing h1 <- v1, h2 <- v2.
  SteadyStateOptions options;
  options.interval = 100.0;
  options.tolerance = 1e-12;
  options.max_time = 1e5;
  GainSettings settings;
  settings.outputs = {0, 1};
  settings.inputs = {0, 1};
  const GainMatrix gains = gain_matrix(plant(), plant().default_initial_state(),
                                       {inputs_, disturbances_, parameters_}, settings, options);
  const auto rga = relative_gain_array(gains.gain);
  EXPECT_NEAR(rga(0, 0), gamma1 * gamma2 / (gamma1 + gamma2 - 1.0), 1e-4);
  EXPECT_NEAR(rga(0, 0), -1.0 / 15.0, 1e-4);
  EXPECT_EQ(suggest_pairing(rga), (std::vector<std::size_t>{1, 0}));
}

TEST_F(FourTankTest, AnalyticJacobianMatchesFiniteDifferences) {
  expect_jacobian_matches_differences(plant().default_initial_state(), 1e-3);
  inputs_ = {9.0, 0.5};
  expect_jacobian_matches_differences({0.01, 0.7, 0.3, 0.002}, 1e-3);
}

}  // namespace
}  // namespace gs
