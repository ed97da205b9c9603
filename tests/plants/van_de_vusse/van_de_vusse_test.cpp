// The van_de_vusse plant: Chen et al.'s operating point is its steady state, the A atoms and the
// energy close, and, the property the benchmark is about, the steady cB has an interior maximum
// in the dilution rate (found here by the project's steady-state sweep, with the nominal QK).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/design/operating_points.hpp"
#include "plant_test_support.hpp"

namespace gs {
namespace {

// Chen et al. 1995's constants, written out again so the test does not trust the plant's
// defaults. Time in h, concentrations in mol/L, temperatures in degC, heats in kJ.
constexpr double k10 = 1.287e12, k20 = 1.287e12, k30 = 9.043e9, E1 = 9758.3, E2 = 9758.3,
                 E3 = 8560.0, dH_AB = 4.2, dH_BC = -11.0, dH_AD = -41.85, rho = 0.9342, Cp = 3.01,
                 Cp_K = 2.0, A_R = 0.215, V_R = 10.0, m_K = 5.0, k_w = 4032.0, cA0 = 5.1,
                 Tin = 104.9, nominal_FV = 14.19, nominal_QK = -1113.5;

enum : std::size_t { cA, cB, T, TK };

struct Rates {
  double k1, k2, k3;
};
Rates rates_at(double temperature_celsius) {
  const double kelvin = temperature_celsius + 273.15;
  return {k10 * std::exp(-E1 / kelvin), k20 * std::exp(-E2 / kelvin), k30 * std::exp(-E3 / kelvin)};
}

class VanDeVusseTest : public testing::PlantFixture {
 protected:
  VanDeVusseTest() : PlantFixture("van_de_vusse") {}

  SteadyStateOptions steady_options() const {
    SteadyStateOptions options;
    options.interval = 0.05;  // h: a few reactor time constants
    options.tolerance = 1e-10;
    options.max_time = 200.0;
    options.integrator.method = IntegrationMethod::cvode_bdf;
    options.integrator.rtol = options.integrator.atol = 1e-11;
    return options;
  }
  OperatingConditions conditions() const { return {inputs_, disturbances_, parameters_}; }
};

TEST_F(VanDeVusseTest, DeclaresItsVariables) {
  EXPECT_EQ(plant().time_unit(), "h");
  ASSERT_EQ(plant().state_count(), 4u);
  const char* const names[] = {"cA", "cB", "T", "TK"};
  const char* const units[] = {"mol/L", "mol/L", "degC", "degC"};
  const double lower[] = {0.0, 0.0, -273.15, -273.15};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(plant().states()[i].name, names[i]);
    EXPECT_EQ(plant().states()[i].unit, units[i]);
    EXPECT_EQ(plant().states()[i].lower, lower[i]) << names[i];
    EXPECT_EQ(plant().states()[i].upper, std::numeric_limits<double>::infinity()) << names[i];
  }
  EXPECT_EQ(plant().default_initial_state(),
            (std::vector<double>{2.1402105, 1.0903044, 114.191084, 112.906593}));
  ASSERT_EQ(plant().input_count(), 2u);
  EXPECT_EQ(plant().inputs()[0].name, "FV");
  EXPECT_EQ(plant().inputs()[0].unit, "1/h");
  EXPECT_EQ(plant().inputs()[0].lower, 3.0);
  EXPECT_EQ(plant().inputs()[0].upper, 35.0);
  EXPECT_EQ(plant().inputs()[1].name, "QK");
  EXPECT_EQ(plant().inputs()[1].unit, "kJ/h");
  EXPECT_EQ(plant().inputs()[1].lower, -9000.0);
  EXPECT_EQ(plant().inputs()[1].upper, 0.0);
  EXPECT_EQ(plant().nominal_inputs(), (std::vector<double>{14.19, -1113.5}));
  EXPECT_EQ(plant().disturbance_index("cA0"), 0u);
  EXPECT_EQ(plant().disturbance_index("Tin"), 1u);
  EXPECT_EQ(plant().nominal_disturbances(), (std::vector<double>{5.1, 104.9}));
  const char* const parameter_names[] = {
      "k10",   "k20", "k30", "E1_over_R", "E2_over_R", "E3_over_R", "dH_AB", "dH_BC",
      "dH_AD", "rho", "Cp",  "Cp_K",      "A_R",       "V_R",       "m_K",   "k_w"};
  const double values[] = {k10,   k20, k30, E1,   E2,  E3,  dH_AB, dH_BC,
                           dH_AD, rho, Cp,  Cp_K, A_R, V_R, m_K,   k_w};
  ASSERT_EQ(plant().parameter_count(), std::size(values));
  for (std::size_t i = 0; i < std::size(values); ++i) {
    EXPECT_EQ(plant().parameters()[i].name, parameter_names[i]);
    EXPECT_EQ(plant().default_parameters()[i], values[i]) << parameter_names[i];
  }
}

TEST_F(VanDeVusseTest, ThePapersOperatingPointIsASteadyState) {
  // x0: dx/dt below 3e-6 mol/(L h) and 5e-5 K/h, against balance terms of 30 mol/(L h) and
  // 900 K/h (the jacket's exchange over its heat capacity).
  const auto at_x0 = derivatives(plant().default_initial_state());
  EXPECT_NEAR(at_x0[cA], 0.0, 3e-6);
  EXPECT_NEAR(at_x0[cB], 0.0, 3e-6);
  EXPECT_NEAR(at_x0[T], 0.0, 5e-5);
  EXPECT_NEAR(at_x0[TK], 0.0, 5e-5);

  // The steady state the plant settles to from the printed point rounds to the printed point,
  // which is not a steady state to its last digit: T and TK are rounded to 0.1 K.
  const std::vector<double> printed{2.14, 1.09, 114.2, 112.9};
  SteadyStateSolver solver(plant(), steady_options());
  const SteadyState settled = solver.solve(printed, conditions());
  ASSERT_TRUE(settled.converged) << settled.problem;
  EXPECT_NEAR(settled.state[cA], 2.1402105, 1e-7);
  EXPECT_NEAR(settled.state[cB], 1.0903044, 1e-7);
  EXPECT_NEAR(settled.state[T], 114.191084, 1e-6);
  EXPECT_NEAR(settled.state[TK], 112.906593, 1e-6);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(settled.state[i], printed[i], i < T ? 0.005 : 0.05) << plant().states()[i].name;
  const auto at_printed = derivatives(printed);
  EXPECT_NEAR(at_printed[cA], -0.015465, 1e-6);
  EXPECT_NEAR(at_printed[cB], 0.014676, 1e-6);
  EXPECT_NEAR(at_printed[T], -0.55983, 1e-5);
  EXPECT_NEAR(at_printed[TK], 1.3444, 1e-4);
}

TEST_F(VanDeVusseTest, TheOperatingPointIsStable) {
  std::vector<double> j(16);
  plant().jacobian(0.0, plant().default_initial_state(), {inputs_, disturbances_, parameters_}, j);
  const Eigen::Map<const Eigen::Matrix4d> jacobian(j.data());
  const Eigen::Vector4cd eigenvalues = jacobian.eigenvalues();
  for (const auto& lambda : eigenvalues)
    EXPECT_LT(lambda.real(), 0.0) << lambda;
}

TEST_F(VanDeVusseTest, TheAAtomsAndTheEnergyClose) {
  // At any state: A and B leave only by the outflow, B -> C and 2A -> D; the heat the wall
  // carries from the reactor is the heat the jacket gains, so it cancels from the total.
  const std::vector<std::vector<double>> states{
      plant().default_initial_state(), {0.5, 2.0, 130.0, 90.0}, {4.0, 0.1, 95.0, 120.0}};
  const std::vector<std::vector<double>> held_inputs{{14.19, -1113.5}, {3.0, -9000.0}, {35.0, 0.0}};
  for (const auto& x : states) {
    for (const auto& u : held_inputs) {
      inputs_ = u;
      const auto dxdt = derivatives(x);
      const Rates k = rates_at(x[T]);
      const double dilution = u[0], heat = u[1];
      const double r1 = k.k1 * x[cA], r2 = k.k2 * x[cB], r3 = k.k3 * x[cA] * x[cA];
      const double a_and_b = dilution * (cA0 - x[cA] - x[cB]) - r2 - r3;
      EXPECT_NEAR(dxdt[cA] + dxdt[cB], a_and_b, 1e-10 * std::max(1.0, std::abs(a_and_b)));
      const double reactor_capacity = rho * Cp * V_R;  // kJ/K
      const double energy = reactor_capacity * dilution * (Tin - x[T]) + heat -
                            V_R * (r1 * dH_AB + r2 * dH_BC + r3 * dH_AD);
      EXPECT_NEAR(reactor_capacity * dxdt[T] + m_K * Cp_K * dxdt[TK], energy,
                  1e-10 * std::max(1.0, std::abs(energy)));
    }
  }

  // At the steady state the A atoms of the feed leave as A, B, C and D: cA + cB + cC + 2 cD = cA0
  // with C and D, which the plant does not carry, from their own balances.
  const auto x = plant().default_initial_state();
  const Rates k = rates_at(x[T]);
  const double cC = k.k2 * x[cB] / nominal_FV;
  const double cD = 0.5 * k.k3 * x[cA] * x[cA] / nominal_FV;
  EXPECT_NEAR(x[cA] + x[cB] + cC + 2.0 * cD, cA0, 1e-6);
}

TEST_F(VanDeVusseTest, WithoutReactionsTheReactorOnlyDilutesAndExchangesHeat) {
  for (const char* name : {"k10", "k20", "k30"})
    parameters_[plant().parameter_index(name)] = 0.0;
  const std::vector<double> x0 = plant().default_initial_state();
  const double dilution = nominal_FV;
  integrate(x0, 0.01, 50, [&](std::size_t step, const std::vector<double>& x) {
    const double t = 0.01 * static_cast<double>(step + 1);
    EXPECT_NEAR(x[cA], cA0 + (x0[cA] - cA0) * std::exp(-dilution * t), 1e-8);
    EXPECT_NEAR(x[cB], x0[cB] * std::exp(-dilution * t), 1e-8);
  });
  // The temperatures settle where the feed takes up the jacket's duty and the wall carries it:
  // T = Tin + QK / (rho Cp V_R F/V), TK = T + QK / (k_w A_R).
  const auto x = integrate(x0, 0.1, 20);
  const double t_inf = Tin + nominal_QK / (rho * Cp * V_R * dilution);
  EXPECT_NEAR(x[T], t_inf, 1e-6);
  EXPECT_NEAR(x[TK], t_inf + nominal_QK / (k_w * A_R), 1e-6);
  EXPECT_NEAR(t_inf, 102.109375, 1e-6);
}

TEST_F(VanDeVusseTest, IntegrationFromTheOperatingPointStaysThere) {
  const auto x0 = plant().default_initial_state();
  integrate(x0, 0.005, 100, [&](std::size_t step, const std::vector<double>& x) {
    EXPECT_NEAR(x[cA], x0[cA], 1e-6) << "after step " << step;
    EXPECT_NEAR(x[cB], x0[cB], 1e-6) << "after step " << step;
    EXPECT_NEAR(x[T], x0[T], 1e-5) << "after step " << step;
    EXPECT_NEAR(x[TK], x0[TK], 1e-5) << "after step " << step;
  });
}

TEST_F(VanDeVusseTest, SteadyCbHasAnInteriorMaximumInTheDilutionRate) {
  // QK held at its nominal -1113.5 kJ/h; F/V over its whole range in steps of 0.1 1/h.
  const std::size_t dilution = plant().input_index("FV");
  SweepAxis axis{.input = dilution, .values = {}};
  for (int i = 0; i <= 320; ++i)
    axis.values.push_back(3.0 + 0.1 * i);
  const auto sweep = sweep_steady_states(plant(), plant().default_initial_state(), conditions(),
                                         {axis}, steady_options(), true);
  ASSERT_EQ(sweep.size(), axis.values.size());
  std::vector<double> cb;
  for (const auto& point : sweep) {
    ASSERT_TRUE(point.result.converged)
        << "F/V = " << point.inputs[dilution] << ": " << point.result.problem;
    cb.push_back(point.result.state[cB]);
  }
  const auto top = static_cast<std::size_t>(std::max_element(cb.begin(), cb.end()) - cb.begin());
  ASSERT_GT(top, 0u);
  ASSERT_LT(top, cb.size() - 1);
  EXPECT_NEAR(axis.values[top], 14.7, 1e-9);
  // One maximum: cB rises up to it and falls after it (the gain changes sign once).
  for (std::size_t i = 1; i < cb.size(); ++i) {
    if (i <= top)
      EXPECT_GT(cb[i], cb[i - 1]) << "F/V = " << axis.values[i];
    else
      EXPECT_LT(cb[i], cb[i - 1]) << "F/V = " << axis.values[i];
  }
  // The parabola through the three grid points around the top places the maximum between them.
  const double h = 0.1;
  const double left = cb[top - 1], middle = cb[top], right = cb[top + 1];
  const double vertex = axis.values[top] + 0.5 * h * (left - right) / (left - 2.0 * middle + right);
  EXPECT_NEAR(vertex, 14.7434, 1e-3);
  EXPECT_NEAR(middle, 1.0906482, 1e-7);  // at F/V = 14.7, the grid point
  // The ends of the range and the nominal point, all below the top.
  EXPECT_NEAR(cb.front(), 0.8634154, 1e-7);
  EXPECT_NEAR(cb.back(), 0.8914334, 1e-7);
  EXPECT_NEAR(cb[112], 1.0903169, 1e-7);  // F/V = 14.2, next to the nominal 14.19
  // Where cB peaks the reactor is only 0.006 K warmer than at the operating point: the maximum
  // is that of the kinetics at an almost constant temperature (the next test holds T).
  EXPECT_NEAR(sweep[top].result.state[T], 114.197, 1e-3);
}

TEST_F(VanDeVusseTest, HeldAtTheOperatingTemperatureCbPeaksAtAlmostTheSameDilutionRate) {
  // T held at 114.2 degC by QK (the operating-point solver) instead of QK held: the isothermal
  // benchmark of the literature, whose cB(F/V) follows from the rate constants at 114.2 degC
  // alone. The peak is at F/V = 14.7445, where cB = 1.090654 mol/L.
  const design::OperatingPointProblem problem{
      .controlled = {T}, .manipulated = {plant().input_index("QK")}, .held = conditions()};
  const auto cb_at = [&](double dilution) {
    design::OperatingPointProblem at = problem;
    at.held.inputs[plant().input_index("FV")] = dilution;
    const std::vector<double> target{114.2};
    const auto point = design::solve_operating_point(
        plant(), at, target, plant().default_initial_state(), at.held.inputs, {});
    EXPECT_TRUE(point.found()) << point.problem;
    // The closed form: cA from k3 cA^2 + (k1 + F/V) cA - F/V cA0 = 0, cB = k1 cA / (F/V + k2).
    const Rates k = rates_at(114.2);
    const double b = k.k1 + dilution;
    const double ca = (-b + std::sqrt(b * b + 4.0 * k.k3 * dilution * cA0)) / (2.0 * k.k3);
    EXPECT_NEAR(point.state[cA], ca, 1e-9);
    EXPECT_NEAR(point.state[cB], k.k1 * ca / (dilution + k.k2), 1e-9);
    return point.state[cB];
  };
  const double peak = cb_at(14.7445);
  EXPECT_NEAR(peak, 1.090654, 1e-6);
  EXPECT_GT(peak, cb_at(14.7445 - 0.05));
  EXPECT_GT(peak, cb_at(14.7445 + 0.05));
}

TEST_F(VanDeVusseTest, AnalyticJacobianMatchesFiniteDifferences) {
  expect_jacobian_matches_differences(plant().default_initial_state());
  expect_jacobian_matches_differences({0.5, 2.0, 130.0, 90.0});
  inputs_ = {35.0, -9000.0};
  disturbances_ = {6.0, 95.0};
  expect_jacobian_matches_differences({4.0, 0.1, 95.0, 120.0});
}

}  // namespace
}  // namespace gs
