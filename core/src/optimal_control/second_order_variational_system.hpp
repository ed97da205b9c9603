#pragma once
// The variational equations of a plant to second order, as a plant: one integration over a
// control interval gives x(t + dt), its first-order sensitivities to v = (x(t), u) and the
// curvature of the flow map, so the exact Hessian of a shooting interval costs one integration of
// a larger system instead of n + m + 1 integrations of the first-order one differenced.
//
// With S (n x p, p = n + m, column a = dx/dv_a), D_a = (S_a, e_a) the direction in y = (x, u) of
// column a (e_a the (a - n)-th unit input for a >= n, 0 otherwise), J = [df/dx, df/du] and
//   x' = f,  S_a' = J D_a,
// the second derivatives T_ab = d2x/dv_a dv_b follow T_ab' = df/dx T_ab + f''[D_a, D_b], where
// f''[D_a, D_b] = (J(y + h D_a) - J(y - h D_a)) D_b / (2 h): central differences of the
// plant's Jacobians along D_a (the plant gives no second derivatives), 1 + 2 p Jacobians per
// evaluation. Forward ones (1 + p) were about 10 % faster on the paper's CSTR but err by
// sqrt(eps) |J|, up to 5 % of the CSTR's smaller Hessian entries (its Arrhenius terms make |J|
// large). h is cbrt(eps) relative with analytic Jacobians (error ~ eps^(2/3) |J|); eps^(2/9)
// relative with differenced ones, whose own error eps^(2/3) / h then balances the truncation h^2.
//
// Two layouts (a pair, index ab, in the order (0,0), (1,0), (1,1), (2,0), ...):
// - full: z = [x, S, T (n x p (p + 1) / 2)], every T_ab.
// - weighted: what a Lagrangian needs, lambda^T T_ab(t + dt), for a lambda known beforehand:
//   z = [x, S, mu (n), q (p (p + 1) / 2)] with mu' = -df/dx^T mu, mu(t) = S_x(t + dt)^T lambda
//   (so mu(t + dt) = lambda) and q_ab' = mu^T f''[D_a, D_b], q(t) = 0: then q_ab(t + dt) =
//   lambda^T T_ab(t + dt). p (p + 1) / 2 + n states instead of n p (p + 1) / 2, and mu^T J
//   instead of J differenced. The adjoint runs forward, against its stable direction: the
//   caller checks mu(t + dt) = lambda and integrates the full layout where it is not.
// A non-finite dx/dt or Jacobian throws IntegrationError, as VariationalSystem's does.
// Keeps work buffers (mutable): each solver owns its own instance.

#include <algorithm>
#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "gainsched/plant.hpp"

namespace gs::detail {

class SecondOrderVariationalSystem final : public Plant {
 public:
  enum class Layout { full, weighted };
  /// `model` must outlive this object.
  SecondOrderVariationalSystem(const Plant& model, Layout layout);

  std::size_t directions() const { return p_; }  ///< p = n + m
  std::size_t pairs() const { return p_ * (p_ + 1) / 2; }
  std::size_t augmented_size() const {
    return n_ * (1 + p_) + (layout_ == Layout::full ? n_ * pairs() : n_ + pairs());
  }
  /// Index of the pair (a, b), either order.
  std::size_t pair(std::size_t a, std::size_t b) const {
    const std::size_t high = std::max(a, b);
    return high * (high + 1) / 2 + std::min(a, b);
  }
  /// full: offset in z of T_ab (n values); weighted: of q_ab (one value).
  std::size_t second_order_offset(std::size_t a, std::size_t b) const {
    return layout_ == Layout::full ? n_ * (1 + p_) + n_ * pair(a, b) : n_ * (2 + p_) + pair(a, b);
  }
  /// weighted: offset in z of mu (n values).
  std::size_t adjoint_offset() const { return n_ * (1 + p_); }
  /// Writes z = [x, [I 0], 0] from the model state x; weighted: mu = `adjoint`.
  void start(std::span<const double> x, std::span<double> z,
             std::span<const double> adjoint = {}) const;

  void derivatives(double t, std::span<const double> z, const PlantInputs& held,
                   std::span<double> dzdt) const override;
  std::string_view time_unit() const override { return model_.time_unit(); }
  /// df/dx on the diagonal blocks of x, S and T (-df/dx^T on mu's), as VariationalSystem's:
  /// enough for Newton iterations.
  bool has_jacobian() const override { return true; }
  void jacobian(double t, std::span<const double> z, const PlantInputs& held,
                std::span<double> dzdz) const override;

 private:
  // J = [df/dx, df/du] (n x p, column-major) at (x, inputs) into `out`; throws when not finite.
  void full_jacobian(double t, std::span<const double> x, std::span<const double> inputs,
                     const PlantInputs& held, double* out) const;
  // J D_a, row i, with J column-major n x p and S from z.
  double along(const double* J, const double* S, std::size_t a, std::size_t i) const;

  const Plant& model_;
  Layout layout_;
  std::size_t n_;
  std::size_t m_;
  std::size_t p_;
  bool analytic_;
  double relative_step_;
  mutable std::vector<double> jacobian_, plus_, minus_, shifted_state_, shifted_inputs_, weighted_,
      scratch_;
};

}  // namespace gs::detail
