// The multistage_extraction plant: the column's total solute balance, what each stage transfers
// (nothing at equilibrium Y^2 = m X, the same amount lost by the liquid as gained by the gas), the
// clipped equilibrium for negative Y, and the steady state at the nominal flows.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "plant_test_support.hpp"

namespace gs {
namespace {

constexpr double Vl = 5.0, Vg = 5.0, Kla = 5.0, X0 = 0.6, Y6 = 0.05;
constexpr std::size_t kStages = 5;

class ExtractionTest : public testing::PlantFixture {
 protected:
  ExtractionTest() : PlantFixture("multistage_extraction") {}

  double L() const { return inputs_[0]; }
  double G() const { return inputs_[1]; }
  static double X(const std::vector<double>& x, std::size_t stage) { return x[2 * stage]; }
  static double Y(const std::vector<double>& x, std::size_t stage) { return x[2 * stage + 1]; }

  // The solute stage i's liquid loses and its gas gains, each from its own balance.
  double lost_by_liquid(const std::vector<double>& x, const std::vector<double>& dxdt,
                        std::size_t i) const {
    const double x_in = i == 0 ? disturbances_[0] : X(x, i - 1);
    return L() * (x_in - X(x, i)) - Vl * dxdt[2 * i];
  }
  double gained_by_gas(const std::vector<double>& x, const std::vector<double>& dxdt,
                       std::size_t i) const {
    const double y_in = i + 1 == kStages ? disturbances_[1] : Y(x, i + 1);
    return Vg * dxdt[2 * i + 1] - G() * (y_in - Y(x, i));
  }
};

TEST_F(ExtractionTest, DeclaresItsVariables) {
  ASSERT_EQ(plant().state_count(), 10u);
  EXPECT_EQ(plant().states()[0].name, "X1");
  EXPECT_EQ(plant().states()[1].name, "Y1");
  EXPECT_EQ(plant().states()[8].name, "X5");
  EXPECT_EQ(plant().states()[9].name, "Y5");
  EXPECT_EQ(plant().default_initial_state(),
            (std::vector<double>{0.55, 0.3, 0.45, 0.25, 0.4, 0.2, 0.35, 0.15, 0.25, 0.1}));
  ASSERT_EQ(plant().input_count(), 2u);
  EXPECT_EQ(plant().inputs()[0].name, "L");
  EXPECT_EQ(plant().inputs()[0].lower, 5.0);
  EXPECT_EQ(plant().inputs()[0].upper, 500.0);
  EXPECT_EQ(plant().inputs()[1].name, "G");
  EXPECT_EQ(plant().inputs()[1].lower, 10.0);
  EXPECT_EQ(plant().inputs()[1].upper, 1000.0);
  EXPECT_EQ(plant().nominal_disturbances(), (std::vector<double>{X0, Y6}));
  EXPECT_EQ(plant().default_parameters(), (std::vector<double>{5.0, 5.0, 1.0, 5.0, 2.0}));
}

TEST_F(ExtractionTest, TotalSoluteChangesByWhatTheFlowsBringAndTake) {
  const std::vector<std::vector<double>> states{
      plant().default_initial_state(), {0.1, 0.9, 0.7, 0.05, 0.0, 0.3, 0.45, 0.6, 0.2, 0.02}};
  for (const auto& x : states) {
    for (const auto& flows : std::vector<std::vector<double>>{{120.0, 150.0}, {5.0, 1000.0}}) {
      inputs_ = flows;
      const auto dxdt = derivatives(x);
      double held = 0.0;
      for (std::size_t i = 0; i < kStages; ++i)
        held += Vl * dxdt[2 * i] + Vg * dxdt[2 * i + 1];
      const double through = L() * (X0 - X(x, 4)) + G() * (Y6 - Y(x, 0));
      EXPECT_NEAR(held, through, 1e-12 * (L() + G()));
      for (std::size_t i = 0; i < kStages; ++i) {
        EXPECT_NEAR(lost_by_liquid(x, dxdt, i), gained_by_gas(x, dxdt, i), 1e-12 * (L() + G()));
        // Q_i = Kla (X_i - Y_i^2 / m) Vl.
        EXPECT_NEAR(lost_by_liquid(x, dxdt, i), Kla * (X(x, i) - Y(x, i) * Y(x, i)) * Vl,
                    1e-12 * (L() + G()));
      }
    }
  }
}

TEST_F(ExtractionTest, NothingIsTransferredAtEquilibrium) {
  // Every stage at its own equilibrium Y^2 = m X (with m = 2 here), stages at different
  // concentrations so the flows do move solute between them.
  parameters_[plant().parameter_index("m")] = 2.0;
  std::vector<double> x(10);
  const double liquid[kStages] = {0.5, 0.4, 0.3, 0.2, 0.1};
  for (std::size_t i = 0; i < kStages; ++i) {
    x[2 * i] = liquid[i];
    x[2 * i + 1] = std::sqrt(2.0 * liquid[i]);
  }
  const auto dxdt = derivatives(x);
  for (std::size_t i = 0; i < kStages; ++i) {
    EXPECT_NEAR(lost_by_liquid(x, dxdt, i), 0.0, 1e-12) << "stage " << i + 1;
    EXPECT_NEAR(gained_by_gas(x, dxdt, i), 0.0, 1e-12) << "stage " << i + 1;
  }
  // A column all at one equilibrium, fed at it, does not move at all.
  disturbances_ = {0.3, std::sqrt(0.6)};
  for (std::size_t i = 0; i < kStages; ++i) {
    x[2 * i] = 0.3;
    x[2 * i + 1] = std::sqrt(0.6);
  }
  for (const double rate : derivatives(x))
    EXPECT_NEAR(rate, 0.0, 1e-13);
}

TEST_F(ExtractionTest, ANegativeGasConcentrationCountsAsSoluteFree) {
  std::vector<double> x = plant().default_initial_state();
  for (const double y : {0.0, -0.01, -0.5}) {
    x[3] = y;  // Y2
    const auto dxdt = derivatives(x);
    // The full driving force X2 - 0 goes from liquid to gas: Y2 is pushed back up.
    EXPECT_NEAR(lost_by_liquid(x, dxdt, 1), Kla * X(x, 1) * Vl, 1e-12);
    EXPECT_GT(dxdt[3], 0.0);
  }
  expect_jacobian_matches_differences(x);
}

TEST_F(ExtractionTest, SettlesAtTheNominalFlowsToABalancedSteadyState) {
  const auto x = integrate(plant().default_initial_state(), 0.1, 50);
  // Literal values from an independent RK4 integration of the same equations.
  EXPECT_NEAR(X(x, 4), 0.25657, 1e-5);
  EXPECT_NEAR(Y(x, 0), 0.32474, 1e-5);
  EXPECT_NEAR(X(x, 0), 0.51473, 1e-5);
  EXPECT_NEAR(Y(x, 4), 0.09137, 1e-5);
  for (const double rate : derivatives(x))
    EXPECT_NEAR(rate, 0.0, 1e-8);
  // At rest the solute entering equals the solute leaving.
  EXPECT_NEAR(L() * (X0 - X(x, 4)) + G() * (Y6 - Y(x, 0)), 0.0, 1e-7);
}

TEST_F(ExtractionTest, AnalyticJacobianMatchesFiniteDifferences) {
  expect_jacobian_matches_differences(plant().default_initial_state());
  inputs_ = {5.0, 1000.0};
  parameters_[plant().parameter_index("eq_exponent")] = 1.5;
  expect_jacobian_matches_differences({0.1, 0.9, 0.7, 0.05, 0.02, 0.3, 0.45, 0.6, 0.2, 0.02});
}

}  // namespace
}  // namespace gs
