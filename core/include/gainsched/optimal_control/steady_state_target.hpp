#pragma once
// The steady-state target of a setpoint and the terminal weight around it: what the `nmpc`
// controller's `terminal_cost: lqr` adds to its problem (docs/mpc.md#terminal-cost-and-target).
//
// The target (x_s, u_s) solves
//   minimise   1/2 sum_k w_k (x[s_k] - r_k)^2 + 1/2 eps sum_i ((z_i - z0_i) / scale_i)^2
//   subject to f(x, u, d; p) = 0,  lower <= u <= upper
// over z = (x, u), from a guess z0 (the measured state and the inputs applied, or the previous
// target): the steady state whose tracked states meet the setpoints r or, where none does (an
// unreachable setpoint), come nearest to them in the loop's own weights w. The small eps term
// picks, among the steady states that meet r equally well, the one nearest the guess: the branch
// the plant is on, never the far side of a maximum of the steady-state map. The constraint is
// enforced by a penalty (weight 1e8 times the largest w on the rates scaled by the states'
// magnitudes), solved by Levenberg-Marquardt over the plant's derivatives (Plant::jacobian when
// it has one) with the inputs projected onto their box, then made exact by Newton on the states
// with the inputs held (where df/dx is invertible). solve() allocates (dense factorisations): it
// runs only when the setpoint changes.

#include <cstddef>
#include <span>
#include <vector>

#include "gainsched/plant.hpp"

namespace gs {

struct SteadyStateTarget {
  std::vector<double> state;   ///< x_s (n)
  std::vector<double> inputs;  ///< u_s (m)
  /// sqrt(sum_k w_k (x_s[s_k] - r_k)^2): 0 when the setpoints are met.
  double distance = 0.0;
  bool reachable = false;  ///< every |x_s[s_k] - r_k| <= 1e-6 max(1, |r_k|)
  bool converged = false;  ///< a minimum found, and a steady state (else the best point reached)
  std::size_t iterations = 0;
};

class SteadyStateTargetSolver {
 public:
  /// `plant` must outlive the solver; `tracked` are the state indices s_k, `weights` the w_k.
  SteadyStateTargetSolver(const Plant& plant, std::vector<std::size_t> tracked,
                          std::vector<double> weights);

  /// The target of `setpoints` (one per tracked state) from the guess (x0, u0), the inputs within
  /// [lower, upper], under `disturbances` and `parameters` held.
  SteadyStateTarget solve(std::span<const double> x0, std::span<const double> u0,
                          std::span<const double> setpoints, std::span<const double> lower,
                          std::span<const double> upper, std::span<const double> disturbances,
                          std::span<const double> parameters) const;

  /// The distinct steady states of `setpoints` on the branches of the steady-state map: solve()
  /// from the guess (x0, u0) first, then from x0 with every input that has a finite range
  /// (lower < upper) at lower + t (upper - lower), t = 0.05, 0.275, 0.5, 0.725, 0.95, the others
  /// at u0. Kept: where any meets the setpoints (SteadyStateTarget::reachable), those that do;
  /// else the converged ones nearest to them (a distance within 1e-6 relative, or 1e-9, of the
  /// best); one per steady state (two are the same when every input agrees to 1e-4 of its range,
  /// or 1e-6 relative, and every state to 1e-4 relative). The
  /// solve from the guess comes first whenever it is kept: where the map has one branch, the
  /// result is solve()'s. Empty when none is kept (none meets the setpoints, none converges).
  std::vector<SteadyStateTarget> candidates(std::span<const double> x0, std::span<const double> u0,
                                            std::span<const double> setpoints,
                                            std::span<const double> lower,
                                            std::span<const double> upper,
                                            std::span<const double> disturbances,
                                            std::span<const double> parameters) const;

 private:
  const Plant& plant_;
  std::vector<std::size_t> tracked_;
  std::vector<double> weights_;
};

/// The terminal weight of an LQR about a steady state: P of the discrete algebraic Riccati
/// equation P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA, with A, B the plant linearised at (x_s, u_s)
/// and discretised over dt with the inputs held (the exponential of [[df/dx, df/du], [0, 0]] dt),
/// Q = sum_k w_k e_{s_k} e_{s_k}' and R = diag(input_weights). Row-major n x n into `p`.
/// Returns false (and leaves `p` as Q) when the Riccati iteration does not converge (a mode the
/// inputs cannot stabilise, or one it cannot see that is unstable).
bool lqr_terminal_weight(const Plant& plant, std::span<const double> x_s,
                         std::span<const double> u_s, std::span<const double> disturbances,
                         std::span<const double> parameters, double dt,
                         std::span<const std::size_t> tracked, std::span<const double> weights,
                         std::span<const double> input_weights, std::span<double> p);

}  // namespace gs
