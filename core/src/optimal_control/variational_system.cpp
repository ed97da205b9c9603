#include "variational_system.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "gainsched/plant_derivatives.hpp"

namespace gs::detail {

VariationalSystem::VariationalSystem(const Plant& model)
    : model_(model),
      n_(model.state_count()),
      m_(model.input_count()),
      dfdx_(n_ * n_),
      dfdu_(n_ * m_),
      scratch_(derivative_scratch_size(model)) {
  for (const auto& s : model.states())
    declare_state({.name = s.name, .unit = s.unit, .description = s.description});
  for (std::size_t i = 0; i < n_ * (n_ + m_); ++i)
    declare_state({.name = fmt::format("sensitivity{}", i), .unit = "", .description = ""});
  for (const auto& u : model.inputs())
    declare_input(u);
  for (const auto& d : model.disturbances())
    declare_disturbance(d);
  for (const auto& p : model.parameters())
    declare_parameter(p);
}

namespace {

bool all_finite(std::span<const double> values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

std::string listed(std::span<const double> values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i)
    text += fmt::format("{}{:.6g}", i > 0 ? ", " : "", values[i]);
  return text + "]";
}

}  // namespace

void VariationalSystem::check_finite(double t, std::span<const double> x, const PlantInputs& held,
                                     std::span<const double> dxdt) const {
  const bool rates = all_finite(dxdt);
  if (rates && all_finite(dfdx_) && all_finite(dfdu_))
    return;
  throw IntegrationError(fmt::format(
      "the plant's derivatives were not finite at t = {:.6g}, x = {}, u = {} ({})", t, listed(x),
      listed(held.inputs), rates ? "in df/dx or df/du" : fmt::format("dx/dt = {}", listed(dxdt))));
}

void VariationalSystem::start(std::span<const double> x, std::span<double> z) const {
  std::fill(z.begin(), z.end(), 0.0);
  std::copy(x.begin(), x.end(), z.begin());
  for (std::size_t i = 0; i < n_; ++i)
    z[n_ + i * n_ + i] = 1.0;
}

void VariationalSystem::model_jacobians(double t, std::span<const double> x,
                                        const PlantInputs& held) const {
  gs::state_jacobian(model_, t, x, held, dfdx_, scratch_);
  gs::input_jacobian(model_, t, x, held, dfdu_, scratch_);
}

void VariationalSystem::derivatives(double t, std::span<const double> z, const PlantInputs& held,
                                    std::span<double> dzdt) const {
  const auto x = z.first(n_);
  model_.derivatives(t, x, held, dzdt.first(n_));
  model_jacobians(t, x, held);
  // At once: an integrator would retry ever smaller steps into the region (1e8 calls), where
  // the shooting solver can back off from a failed evaluation instead.
  check_finite(t, x, held, dzdt.first(n_));
  // Column c of S_x (c < n) and of S_u (c >= n): A s_c, plus column c - n of B for S_u.
  for (std::size_t c = 0; c < n_ + m_; ++c) {
    const double* s = z.data() + n_ + c * n_;
    double* ds = dzdt.data() + n_ + c * n_;
    for (std::size_t i = 0; i < n_; ++i) {
      double sum = c >= n_ ? dfdu_[(c - n_) * n_ + i] : 0.0;
      for (std::size_t k = 0; k < n_; ++k)
        sum += dfdx_[k * n_ + i] * s[k];
      ds[i] = sum;
    }
  }
}

void VariationalSystem::jacobian(double t, std::span<const double> z, const PlantInputs& held,
                                 std::span<double> dzdz) const {
  model_jacobians(t, z.first(n_), held);
  check_finite(t, z.first(n_), held, {});
  const std::size_t size = augmented_size();
  std::fill(dzdz.begin(), dzdz.end(), 0.0);
  for (std::size_t block = 0; block < 1 + n_ + m_; ++block) {
    const std::size_t offset = block * n_;
    for (std::size_t col = 0; col < n_; ++col) {
      for (std::size_t row = 0; row < n_; ++row)
        dzdz[(offset + col) * size + offset + row] = dfdx_[col * n_ + row];
    }
  }
}

}  // namespace gs::detail
