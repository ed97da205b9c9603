#include "optimal_control/second_order_variational_system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/error.hpp"
#include "gainsched/plant_derivatives.hpp"

namespace gs::detail {

namespace {

bool all_finite(const double* values, std::size_t count) {
  return std::all_of(values, values + count, [](double v) { return std::isfinite(v); });
}

// The size of variable k's difference step is relative to max(|value|, |reference|), 1 when
// both are 0: plant_derivatives.hpp's rule.
double step_scale(double value, double reference) {
  const double scale = std::max(std::abs(value), std::abs(reference));
  return scale > 0.0 ? scale : 1.0;
}

}  // namespace

SecondOrderVariationalSystem::SecondOrderVariationalSystem(const Plant& model, Layout layout)
    : model_(model),
      layout_(layout),
      n_(model.state_count()),
      m_(model.input_count()),
      p_(n_ + m_),
      analytic_(model.has_jacobian() && model.has_input_jacobian()),
      relative_step_(analytic_ ? std::cbrt(std::numeric_limits<double>::epsilon())
                               : std::pow(std::numeric_limits<double>::epsilon(), 2.0 / 9.0)),
      jacobian_(n_ * p_),
      plus_(n_ * p_),
      minus_(n_ * p_),
      shifted_state_(n_),
      shifted_inputs_(m_),
      weighted_(p_),
      scratch_(derivative_scratch_size(model)) {
  for (const auto& s : model.states())
    declare_state({.name = s.name, .unit = s.unit, .description = s.description});
  for (std::size_t i = n_; i < augmented_size(); ++i)
    declare_state({.name = fmt::format("second_order{}", i - n_), .unit = "", .description = ""});
  for (const auto& u : model.inputs())
    declare_input(u);
  for (const auto& d : model.disturbances())
    declare_disturbance(d);
  for (const auto& p : model.parameters())
    declare_parameter(p);
}

void SecondOrderVariationalSystem::start(std::span<const double> x, std::span<double> z,
                                         std::span<const double> adjoint) const {
  std::fill(z.begin(), z.end(), 0.0);
  std::copy(x.begin(), x.end(), z.begin());
  for (std::size_t i = 0; i < n_; ++i)
    z[n_ + i * n_ + i] = 1.0;
  if (layout_ == Layout::weighted)
    std::copy(adjoint.begin(), adjoint.end(), z.begin() + static_cast<long>(adjoint_offset()));
}

void SecondOrderVariationalSystem::full_jacobian(double t, std::span<const double> x,
                                                 std::span<const double> inputs,
                                                 const PlantInputs& held, double* out) const {
  const PlantInputs at{inputs, held.disturbances, held.parameters};
  if (analytic_) {  // directly: this runs 1 + p times per evaluation
    model_.jacobian(t, x, at, std::span<double>(out, n_ * n_));
    model_.input_jacobian(t, x, at, std::span<double>(out + n_ * n_, n_ * m_));
  } else {
    gs::state_jacobian(model_, t, x, at, std::span<double>(out, n_ * n_), scratch_);
    gs::input_jacobian(model_, t, x, at, std::span<double>(out + n_ * n_, n_ * m_), scratch_);
  }
  if (!all_finite(out, n_ * p_)) {
    throw IntegrationError(fmt::format(
        "the plant's derivatives were not finite at t = {:.6g}, x = [{:.6g}], u = [{:.6g}] (in "
        "df/dx or df/du)",
        t, fmt::join(x, ", "), fmt::join(inputs, ", ")));
  }
}

double SecondOrderVariationalSystem::along(const double* J, const double* S, std::size_t a,
                                           std::size_t i) const {
  double sum = a >= n_ ? J[a * n_ + i] : 0.0;
  for (std::size_t k = 0; k < n_; ++k)
    sum += J[k * n_ + i] * S[a * n_ + k];
  return sum;
}

void SecondOrderVariationalSystem::derivatives(double t, std::span<const double> z,
                                               const PlantInputs& held,
                                               std::span<double> dzdt) const {
  const auto x = z.first(n_);
  model_.derivatives(t, x, held, dzdt.first(n_));
  if (!all_finite(dzdt.data(), n_)) {
    throw IntegrationError(fmt::format(
        "the plant's derivatives were not finite at t = {:.6g}, x = [{:.6g}], u = "
        "[{:.6g}] (dx/dt = [{:.6g}])",
        t, fmt::join(x, ", "), fmt::join(held.inputs, ", "), fmt::join(dzdt.first(n_), ", ")));
  }
  const double* J = jacobian_.data();
  full_jacobian(t, x, held.inputs, held, jacobian_.data());
  const double* S = z.data() + n_;
  for (std::size_t a = 0; a < p_; ++a) {
    for (std::size_t i = 0; i < n_; ++i)
      dzdt[n_ + a * n_ + i] = along(J, S, a, i);
  }
  const bool full = layout_ == Layout::full;
  const double* mu = z.data() + adjoint_offset();
  if (full) {
    for (std::size_t ab = 0; ab < pairs(); ++ab) {
      const double* T = z.data() + n_ * (1 + p_ + ab);
      double* dT = dzdt.data() + n_ * (1 + p_ + ab);
      for (std::size_t i = 0; i < n_; ++i) {
        double sum = 0.0;
        for (std::size_t k = 0; k < n_; ++k)
          sum += J[k * n_ + i] * T[k];
        dT[i] = sum;
      }
    }
  } else {
    for (std::size_t k = 0; k < n_; ++k) {
      double sum = 0.0;
      for (std::size_t i = 0; i < n_; ++i)
        sum -= J[k * n_ + i] * mu[i];
      dzdt[adjoint_offset() + k] = sum;
    }
  }
  for (std::size_t a = 0; a < p_; ++a) {
    // The step along D_a: h |D_a,k| at most relative_step_ times variable k's scale.
    double largest =
        a >= n_ ? 1.0 / step_scale(held.inputs[a - n_], model_.inputs()[a - n_].nominal) : 0.0;
    for (std::size_t k = 0; k < n_; ++k)
      largest =
          std::max(largest, std::abs(S[a * n_ + k]) / step_scale(x[k], model_.states()[k].initial));
    if (largest == 0.0) {  // D_a = 0: no curvature along it
      for (std::size_t b = 0; b <= a && !full; ++b)
        dzdt[second_order_offset(a, b)] = 0.0;
      continue;
    }
    const double h = relative_step_ / largest;
    for (const double sign : {1.0, -1.0}) {
      for (std::size_t k = 0; k < n_; ++k)
        shifted_state_[k] = x[k] + sign * h * S[a * n_ + k];
      std::copy(held.inputs.begin(), held.inputs.end(), shifted_inputs_.begin());
      if (a >= n_)
        shifted_inputs_[a - n_] += sign * h;
      full_jacobian(t, shifted_state_, shifted_inputs_, held, (sign > 0 ? plus_ : minus_).data());
    }
    // f''[D_a, D_b] = (dJ/dD_a) D_b for every b <= a: one directional difference per a.
    if (full) {
      for (std::size_t k = 0; k < n_ * p_; ++k)
        plus_[k] = (plus_[k] - minus_[k]) / (2.0 * h);
      for (std::size_t b = 0; b <= a; ++b) {
        double* dT = dzdt.data() + second_order_offset(a, b);
        for (std::size_t i = 0; i < n_; ++i)
          dT[i] += along(plus_.data(), S, b, i);
      }
      continue;
    }
    // mu^T (dJ/dD_a), then its product with each D_b.
    for (std::size_t c = 0; c < p_; ++c) {
      double sum = 0.0;
      for (std::size_t i = 0; i < n_; ++i)
        sum += mu[i] * (plus_[c * n_ + i] - minus_[c * n_ + i]);
      weighted_[c] = sum / (2.0 * h);
    }
    for (std::size_t b = 0; b <= a; ++b) {
      double sum = b >= n_ ? weighted_[b] : 0.0;
      for (std::size_t k = 0; k < n_; ++k)
        sum += weighted_[k] * S[b * n_ + k];
      dzdt[second_order_offset(a, b)] = sum;
    }
  }
}

void SecondOrderVariationalSystem::jacobian(double t, std::span<const double> z,
                                            const PlantInputs& held, std::span<double> dzdz) const {
  full_jacobian(t, z.first(n_), held.inputs, held, jacobian_.data());
  const std::size_t size = augmented_size();
  std::fill(dzdz.begin(), dzdz.end(), 0.0);
  const std::size_t blocks = layout_ == Layout::full ? 1 + p_ + pairs() : 1 + p_;
  for (std::size_t offset = 0; offset < blocks * n_; offset += n_) {
    for (std::size_t col = 0; col < n_; ++col) {
      for (std::size_t row = 0; row < n_; ++row)
        dzdz[(offset + col) * size + offset + row] = jacobian_[col * n_ + row];
    }
  }
  if (layout_ == Layout::weighted) {
    const std::size_t offset = adjoint_offset();
    for (std::size_t col = 0; col < n_; ++col) {
      for (std::size_t row = 0; row < n_; ++row)
        dzdz[(offset + col) * size + offset + row] = -jacobian_[row * n_ + col];
    }
  }
}

}  // namespace gs::detail
