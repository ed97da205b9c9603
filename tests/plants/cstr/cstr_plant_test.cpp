// The CSTR plugin against the reference implementation's open-loop trajectory.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plugin_loader.hpp"
#include "reference_table.hpp"

namespace {

using gs::IntegrationMethod;

class CstrTest : public ::testing::Test {
 protected:
  CstrTest() : settings_(gs::ConfigNode::parse("{}", "test")) {
    loader_.add_directory(GAINSCHED_PLUGIN_DIR);
    plant_ = loader_.create_plant("cstr", gs::PlantArgs{settings_});
  }

  gs::ConfigNode settings_;
  gs::PluginLoader loader_;
  gs::PluginPtr<gs::Plant> plant_;
};

TEST_F(CstrTest, DeclaresThePapersVariables) {
  const auto& plant = *plant_;
  ASSERT_EQ(plant.state_count(), 5u);
  EXPECT_EQ(plant.default_initial_state(), (std::vector<double>{0.8, 0.0, 0.0, 327.0, 102.0}));
  const std::vector<std::string> names{"Ca", "Cb", "Cc", "T", "V"};
  for (std::size_t i = 0; i < names.size(); ++i)
    EXPECT_EQ(plant.states()[i].name, names[i]);
  EXPECT_EQ(plant.input_index("Tc"), 0u);
  EXPECT_EQ(plant.input_index("Fin"), 1u);
  EXPECT_EQ(plant.inputs()[0].lower, 290.0);
  EXPECT_EQ(plant.inputs()[0].upper, 450.0);
  EXPECT_EQ(plant.inputs()[1].lower, 99.0);
  EXPECT_EQ(plant.inputs()[1].upper, 105.0);
  EXPECT_EQ(plant.disturbance_index("Caf"), 0u);
  EXPECT_EQ(plant.nominal_disturbances(), std::vector<double>{1.0});
  EXPECT_EQ(plant.parameter_count(), 11u);
  EXPECT_EQ(plant.default_parameters()[plant.parameter_index("k0_BC")], 8.2e10);
  EXPECT_TRUE(plant.has_jacobian());
}

TEST_F(CstrTest, RefusesUnknownSettings) {
  const auto settings = gs::ConfigNode::parse("{volume: 3}", "test");
  EXPECT_THROW(loader_.create_plant("cstr", gs::PlantArgs{settings}), gs::ConfigError);
}

// The largest relative error over every state of every step (absolute below 1e-3 of scale, so
// concentrations near zero do not blow the ratio up), integrating open loop from x0.
double open_loop_error(const gs::Plant& plant, IntegrationMethod method, double tol) {
  gs::IntegratorSettings settings;
  settings.method = method;
  settings.rtol = tol;
  settings.atol = tol;
  const auto integrator = gs::make_integrator(plant, settings);
  const std::vector<double> disturbances{1.0};
  const std::vector<double> parameters = plant.default_parameters();
  std::vector<double> inputs(2);
  std::vector<double> x = plant.default_initial_state();
  const double dt = 100.0 / 119.0;
  double worst = 0.0;
  const auto rows = gs::testing::reference_open_loop();
  EXPECT_EQ(rows.size(), 119u);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    inputs = {rows[k].tc, rows[k].fin};
    integrator->advance({inputs, disturbances, parameters}, static_cast<double>(k) * dt, dt, x);
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double expected = rows[k].state[i];
      // Relative 1e-6, or absolute 1e-9 near zero: a ratio against 1e-3 keeps one scale for both.
      const double error = std::abs(x[i] - expected) / std::max(std::abs(expected), 1e-3);
      worst = std::max(worst, error);
    }
  }
  return worst;
}

struct GoldenCase {
  IntegrationMethod method;
  double tol;
};

// Without this gtest prints the struct's bytes, padding included, into the test's description.
void PrintTo(const GoldenCase& golden, std::ostream* out) {
  *out << gs::method_name(golden.method) << " at tolerance " << golden.tol;
}

class CstrGolden : public CstrTest, public ::testing::WithParamInterface<GoldenCase> {};

TEST_P(CstrGolden, MatchesTheReferenceOpenLoopTrajectory) {
  const auto [method, tol] = GetParam();
  const double worst = open_loop_error(*plant_, method, tol);
  RecordProperty("max_relative_error", std::to_string(worst));
  std::printf("[ info     ] %s at rtol = atol = %g: max relative error %.3g\n",
              std::string(gs::method_name(method)).c_str(), tol, worst);
  EXPECT_LT(worst, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Cstr, CstrGolden,
                         // At 1.5e-8 (the reference's own tolerance) cvode_bdf is 2.5e-6 off;
                         // from 1e-10 on every method sits at the reference's own error, 4.3e-7.
                         ::testing::Values(GoldenCase{IntegrationMethod::cvode_bdf, 1e-10},
                                           GoldenCase{IntegrationMethod::cvode_adams, 1e-10},
                                           GoldenCase{IntegrationMethod::arkode_erk, 1e-10},
                                           GoldenCase{IntegrationMethod::dopri5, 1e-10},
                                           GoldenCase{IntegrationMethod::dp45, 1e-10}),
                         [](const auto& test) {
                           return std::string(gs::method_name(test.param.method));
                         });

TEST_F(CstrTest, AnalyticJacobianMatchesFiniteDifferences) {
  const auto& plant = *plant_;
  const std::vector<double> disturbances{1.0};
  const std::vector<double> parameters = plant.default_parameters();
  const std::size_t n = plant.state_count();
  const std::vector<std::vector<double>> states{plant.default_initial_state(),
                                                {0.2, 0.65, 0.12, 372.5, 99.4}};
  const std::vector<std::vector<double>> input_sets{{302.0, 100.0}, {355.0, 103.5}};
  for (std::size_t s = 0; s < states.size(); ++s) {
    SCOPED_TRACE(s);
    const gs::PlantInputs held{input_sets[s], disturbances, parameters};
    std::vector<double> analytic(n * n);
    plant.jacobian(0.0, states[s], held, analytic);
    std::vector<double> up(n), down(n);
    for (std::size_t column = 0; column < n; ++column) {
      std::vector<double> x_up = states[s];
      std::vector<double> x_down = states[s];
      const double h = 1e-6 * std::max(std::abs(states[s][column]), 1e-2);
      x_up[column] += h;
      x_down[column] -= h;
      plant.derivatives(0.0, x_up, held, up);
      plant.derivatives(0.0, x_down, held, down);
      for (std::size_t row = 0; row < n; ++row) {
        const double numeric = (up[row] - down[row]) / (2.0 * h);
        const double exact = analytic[row + column * n];
        EXPECT_NEAR(exact, numeric, 1e-6 * std::max(std::abs(numeric), 1.0))
            << "d f[" << row << "] / d x[" << column << "]";
      }
    }
  }
}

}  // namespace
