// The exact Hessian of a shooting interval from the second-order variational system (issue 29):
// its second-order sensitivities against the closed form of x' = u x, and the shooting
// transcription's Lagrangian curvature on the paper's CSTR against central differences of the
// transcription's own constraint Jacobian.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"
#include "optimal_control/second_order_variational_system.hpp"
#include "optimal_control/shooting_transcription.hpp"

namespace gs::detail {
namespace {

// x' = u x: x(dt) = x0 exp(u dt), so d2x/dx0^2 = 0, d2x/dx0 du = dt e, d2x/du^2 = x0 dt^2 e.
class BilinearPlant final : public Plant {
 public:
  explicit BilinearPlant(bool analytic) : analytic_(analytic) {
    declare_state({"x", "1", "state", 1.0});
    declare_input({"u", "1", "input", -5.0, 5.0, 0.0});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = held.inputs[0] * x[0];
  }
  bool has_jacobian() const override { return analytic_; }
  void jacobian(double, std::span<const double>, const PlantInputs& held,
                std::span<double> dfdx) const override {
    dfdx[0] = held.inputs[0];
  }
  bool has_input_jacobian() const override { return analytic_; }
  void input_jacobian(double, std::span<const double> x, const PlantInputs&,
                      std::span<double> dfdu) const override {
    dfdu[0] = x[0];
  }

 private:
  bool analytic_;
};

IntegratorSettings tight(IntegrationMethod method) {
  return {.method = method, .rtol = 1e-11, .atol = 1e-11, .max_steps = 100000};
}

using Layout = SecondOrderVariationalSystem::Layout;

// The full layout's T, and the weighted layout's q with lambda = 1 (the adjoint started at
// S_x(dt) = e, the closed form).
void expect_closed_form(bool analytic, Layout layout, double tolerance) {
  const BilinearPlant plant(analytic);
  const SecondOrderVariationalSystem system(plant, layout);
  ASSERT_EQ(system.augmented_size(), layout == Layout::full ? 1U * (1 + 2 + 3) : 1U + 2 + 1 + 3);
  const double x0 = 2.0, u = 0.3, dt = 0.5;
  const double e = std::exp(u * dt);
  std::vector<double> z(system.augmented_size());
  system.start(std::vector<double>{x0}, z, std::vector<double>{e});
  const std::vector<double> inputs{u};
  const auto integrator = make_integrator(system, tight(IntegrationMethod::dp45));
  integrator->advance(PlantInputs{inputs, {}, {}}, 0.0, dt, z);
  if (layout == Layout::weighted) {
    EXPECT_NEAR(z[system.adjoint_offset()], 1.0, 1e-9);
  }
  EXPECT_NEAR(z[0], x0 * e, 1e-9);
  EXPECT_NEAR(z[1], e, 1e-9);            // dx/dx0
  EXPECT_NEAR(z[2], x0 * dt * e, 1e-9);  // dx/du
  EXPECT_NEAR(z[system.second_order_offset(0, 0)], 0.0, tolerance);
  EXPECT_NEAR(z[system.second_order_offset(1, 0)], dt * e, tolerance);
  EXPECT_NEAR(z[system.second_order_offset(0, 1)], dt * e, tolerance);
  EXPECT_NEAR(z[system.second_order_offset(1, 1)], x0 * dt * dt * e, tolerance);
}

TEST(SecondOrderSensitivities, MatchTheClosedFormOfABilinearPlant) {
  for (const Layout layout : {Layout::full, Layout::weighted}) {
    SCOPED_TRACE(layout == Layout::full ? "full" : "weighted");
    // Analytic Jacobians: forward differences along the sensitivities, sqrt(eps) relative.
    expect_closed_form(true, layout, 1e-7);
    // Differenced Jacobians, differenced again: eps^(1/3) relative.
    expect_closed_form(false, layout, 1e-4);
  }
}

// Sum over the lower-triangle list of (row, column) entries: the symmetric matrix as a map.
std::map<std::pair<std::size_t, std::size_t>, double> summed(
    const std::vector<SparseEntry>& structure, const std::vector<double>& values) {
  std::map<std::pair<std::size_t, std::size_t>, double> matrix;
  for (std::size_t e = 0; e < structure.size(); ++e)
    matrix[{structure[e].row, structure[e].column}] += values[e];
  return matrix;
}

TEST(SecondOrderSensitivities, TheCstrsExactHessianEqualsCentralDifferencesOfItsJacobian) {
  const auto experiment = Experiment::parse(
      "name: h\npreset: paper\ncontrollers:\n  c: {plugin: nmpc, settings: {horizon: 3}}\n",
      "h.yaml");
  const Plant& plant = experiment->plant();
  ShootingSettings settings;
  settings.horizon = 3;
  settings.dt = 0.25;
  settings.controlled_states = {0};
  settings.setpoint_error = {1.0};
  settings.input_change = std::vector<double>(plant.input_count(), 0.1);
  settings.integrator = tight(IntegrationMethod::dp45);
  settings.hessian = HessianApproximation::exact;
  ShootingTranscription problem(plant, settings);
  const std::size_t n = plant.state_count();
  const std::vector<double> x0 = plant.default_initial_state();
  std::copy(x0.begin(), x0.end(), problem.initial_state().begin());
  // A point off the trajectory (the shooting gaps open) and multipliers of either sign.
  std::vector<double> w(problem.variable_count());
  for (std::size_t j = 0; j < settings.horizon; ++j) {
    for (std::size_t i = 0; i < plant.input_count(); ++i) {
      const auto& info = plant.inputs()[i];
      w[problem.input_variable(j, i)] =
          info.nominal + (0.1 + 0.05 * double(j)) * (info.upper - info.nominal);
    }
    for (std::size_t i = 0; i < n; ++i)
      w[problem.state_variable(j, i)] = x0[i] * (1.0 + 0.01 * double(j + 1) * (i % 2 ? -1 : 1));
  }
  std::vector<double> lambda(problem.constraint_count());
  for (std::size_t r = 0; r < lambda.size(); ++r)
    lambda[r] = (r % 3 == 0 ? -1.0 : 0.5) * (1.0 + 0.1 * double(r));

  std::vector<double> values(problem.hessian_structure().size());
  problem.hessian_values(w, 0.0, lambda, values);
  const auto hessian = summed(problem.hessian_structure(), values);

  // Reference: d/dw_c of sum_r lambda_r dg_r/dw_a, central differences of jacobian_values.
  const auto& jstructure = problem.jacobian_structure();
  std::vector<double> plus(jstructure.size()), minus(jstructure.size());
  const auto weighted = [&](const std::vector<double>& jacobian, std::size_t a) {
    double sum = 0.0;
    for (std::size_t e = 0; e < jstructure.size(); ++e) {
      if (jstructure[e].column == a)
        sum += lambda[jstructure[e].row] * jacobian[e];
    }
    return sum;
  };
  struct Compared {
    std::size_t row, column;
    double value, reference;
  };
  std::vector<Compared> compared;
  double largest = 0.0;
  for (std::size_t c = 0; c < w.size(); ++c) {
    const double h = 1e-4 * std::max(1.0, std::abs(w[c]));
    std::vector<double> shifted = w;
    shifted[c] = w[c] + h;
    problem.jacobian_values(shifted, plus);
    shifted[c] = w[c] - h;
    problem.jacobian_values(shifted, minus);
    for (std::size_t a = c; a < w.size(); ++a) {
      const double reference = (weighted(plus, a) - weighted(minus, a)) / (2.0 * h);
      const auto found = hessian.find({a, c});
      const double value = found == hessian.end() ? 0.0 : found->second;
      largest = std::max(largest, std::abs(reference));
      compared.push_back({a, c, value, reference});
    }
  }
  // Forward differences of the Jacobians: sqrt(eps) relative to the block's scale, entry by entry
  // (a small entry next to large ones is no more accurate than they are).
  for (const Compared& entry : compared) {
    EXPECT_NEAR(entry.value, entry.reference, 1e-7 * std::max(1.0, largest))
        << "entry (" << entry.row << ", " << entry.column << "), largest " << largest;
  }
  // The check is not vacuous: the CSTR's intervals are curved.
  EXPECT_GT(largest, 1e-3);
}

}  // namespace
}  // namespace gs::detail
