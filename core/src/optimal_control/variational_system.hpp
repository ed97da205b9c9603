#pragma once
// The variational equations of a plant, as a plant: integrating it over one control interval
// gives x(t + dt) and its sensitivities to x(t) and to the held inputs u, so shooting intervals
// are integrated (with their derivatives) by the framework's own integrators.
//
// Its state is z = [x (n), S_x (n x n), S_u (n x m)], S column-major, with
//   x' = f(t, x, u, d),  S_x' = A S_x,  S_u' = A S_u + B,  A = df/dx, B = df/du.
// A non-finite dx/dt or Jacobian throws IntegrationError at once, naming t, x and u: the interval
// ends as a failed evaluation the shooting solver reports to Ipopt (which backs off from it).
// Unlike a plugin plant it keeps work buffers (mutable): each solver owns its own instance.

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "gainsched/plant.hpp"

namespace gs::detail {

class VariationalSystem final : public Plant {
 public:
  /// `model` must outlive this object.
  explicit VariationalSystem(const Plant& model);

  std::size_t model_states() const { return n_; }
  std::size_t model_inputs() const { return m_; }
  /// Size of z: n (1 + n + m).
  std::size_t augmented_size() const { return n_ * (1 + n_ + m_); }
  /// Writes z = [x, I, 0] from the model state x.
  void start(std::span<const double> x, std::span<double> z) const;

  void derivatives(double t, std::span<const double> z, const PlantInputs& held,
                   std::span<double> dzdt) const override;
  std::string_view time_unit() const override { return model_.time_unit(); }
  /// An approximation good enough for the integrators' Newton iterations: A on every diagonal
  /// block, without the second derivatives of f that the exact one would need.
  bool has_jacobian() const override { return true; }
  void jacobian(double t, std::span<const double> z, const PlantInputs& held,
                std::span<double> dzdz) const override;

 private:
  void model_jacobians(double t, std::span<const double> x, const PlantInputs& held) const;
  /// IntegrationError "the plant's derivatives were not finite at t, x, u" when dx/dt, df/dx or
  /// df/du (the last model_jacobians()) holds a NaN or an infinity.
  void check_finite(double t, std::span<const double> x, const PlantInputs& held,
                    std::span<const double> dxdt) const;

  const Plant& model_;
  std::size_t n_;
  std::size_t m_;
  mutable std::vector<double> dfdx_;  // column-major n x n
  mutable std::vector<double> dfdu_;  // column-major n x m
  mutable std::vector<double> scratch_;
};

}  // namespace gs::detail
