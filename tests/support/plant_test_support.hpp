#pragma once
// What every plant physics test needs: the plugin loaded from the build tree, integration of the
// plant with held inputs, and the analytic Jacobian against central differences.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs::testing {

/// A plant plugin loaded from the build tree's plugin folder, with its default values at hand.
class PlantFixture : public ::testing::Test {
 protected:
  explicit PlantFixture(const std::string& name) : settings_(ConfigNode::parse("{}", "test")) {
    loader_.add_directory(GAINSCHED_PLUGIN_DIR);
    plant_ = loader_.create_plant(name, PlantArgs{settings_});
    parameters_ = plant_->default_parameters();
    disturbances_ = plant_->nominal_disturbances();
    inputs_ = plant_->nominal_inputs();
  }

  const Plant& plant() const { return *plant_; }

  std::vector<double> derivatives(const std::vector<double>& x) const {
    std::vector<double> dxdt(plant_->state_count());
    plant_->derivatives(0.0, x, {inputs_, disturbances_, parameters_}, dxdt);
    return dxdt;
  }

  /// x after `steps` intervals of `dt` with the current inputs held; `each` sees every interval's
  /// end state.
  template <class Each>
  std::vector<double> integrate(std::vector<double> x, double dt, std::size_t steps, Each&& each,
                                IntegrationMethod method = IntegrationMethod::cvode_bdf,
                                double tolerance = 1e-10) const {
    IntegratorSettings settings;
    settings.method = method;
    settings.rtol = settings.atol = tolerance;
    const auto integrator = make_integrator(*plant_, settings);
    for (std::size_t k = 0; k < steps; ++k) {
      integrator->advance({inputs_, disturbances_, parameters_}, static_cast<double>(k) * dt, dt,
                          x);
      each(k, x);
    }
    return x;
  }
  std::vector<double> integrate(std::vector<double> x, double dt, std::size_t steps,
                                IntegrationMethod method = IntegrationMethod::cvode_bdf,
                                double tolerance = 1e-10) const {
    return integrate(
        std::move(x), dt, steps, [](std::size_t, const std::vector<double>&) {}, method, tolerance);
  }

  /// Every entry of the analytic Jacobian at x against central differences with a relative step
  /// of 1e-6, to 1e-6 of max(|entry|, scale).
  void expect_jacobian_matches_differences(const std::vector<double>& x, double scale = 1.0) const {
    const std::size_t n = plant_->state_count();
    const PlantInputs held{inputs_, disturbances_, parameters_};
    std::vector<double> analytic(n * n, std::nan(""));
    plant_->jacobian(0.0, x, held, analytic);
    std::vector<double> up(n), down(n);
    for (std::size_t column = 0; column < n; ++column) {
      std::vector<double> x_up = x;
      std::vector<double> x_down = x;
      const double h = 1e-6 * std::max(std::abs(x[column]), 1e-2);
      x_up[column] += h;
      x_down[column] -= h;
      plant_->derivatives(0.0, x_up, held, up);
      plant_->derivatives(0.0, x_down, held, down);
      for (std::size_t row = 0; row < n; ++row) {
        const double numeric = (up[row] - down[row]) / (2.0 * h);
        const double exact = analytic[row + column * n];
        EXPECT_NEAR(exact, numeric, 1e-6 * std::max(std::abs(numeric), scale))
            << "d f[" << row << "] / d x[" << column << "]";
      }
    }
  }

  ConfigNode settings_;
  PluginLoader loader_;
  PluginPtr<Plant> plant_;
  std::vector<double> parameters_;
  std::vector<double> disturbances_;
  std::vector<double> inputs_;
};

}  // namespace gs::testing
