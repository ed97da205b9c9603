#pragma once
// ShootingSolver's problem (gainsched/optimal_control/shooting_solver.hpp) transcribed by direct
// multiple shooting into a nonlinear program over w = [u_0 .. u_{M-1}, x_1 .. x_N]: its data,
// bounds, objective and constraints with their derivatives, and no solver, so that every backend
// (shooting_backend.hpp) solves the very same problem.
//
// The constraints are the N n equalities F(x_j, u_{min(j, M-1)}, d_j) - x_{j+1} = 0, F the model
// integrated over dt together with its sensitivities (the variational system), which give the
// Jacobian; after them the linear rows of the declared constraints (slacked state limits, input
// moves), shooting_solver.hpp. A sparse matrix is a list of (row, column) entries in the order its
// values are written; of the symmetric Hessian only the lower triangle, entries at one position
// summed.

#include <algorithm>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "gainsched/integrator.hpp"
#include "gainsched/optimal_control/shooting_solver.hpp"
#include "gainsched/plant.hpp"
#include "optimal_control/second_order_variational_system.hpp"
#include "optimal_control/variational_system.hpp"

namespace gs::detail {

struct SparseEntry {
  std::size_t row = 0;
  std::size_t column = 0;
};

class ShootingTranscription {
 public:
  /// `model` must outlive the transcription. ConfigError when the settings do not fit the model
  /// or the model has no derivatives.
  ShootingTranscription(const Plant& model, ShootingSettings settings);
  ShootingTranscription(const ShootingTranscription&) = delete;
  ShootingTranscription& operator=(const ShootingTranscription&) = delete;

  const ShootingSettings& settings() const { return settings_; }
  std::size_t horizon() const { return N_; }          ///< N
  std::size_t control_horizon() const { return M_; }  ///< M
  std::size_t state_count() const { return n_; }      ///< n
  std::size_t input_count() const { return m_; }      ///< m

  // The problem's data, as ShootingSolver's accessors of the same names describe it.
  double& start_time() { return t0_; }
  std::span<double> initial_state() { return x0_; }
  std::span<double> previous_inputs() { return u_previous_; }
  std::span<double> setpoints() { return setpoints_; }
  std::span<double> disturbances() { return disturbances_; }
  std::span<double> parameters() { return parameters_; }
  std::span<double> input_lower() { return input_lower_; }
  std::span<double> input_upper() { return input_upper_; }
  std::span<double> target_state() { return target_state_; }
  std::span<double> target_inputs() { return target_inputs_; }
  std::span<double> terminal_matrix() { return terminal_matrix_; }
  std::span<double> target_input_weight() { return target_input_weight_; }

  // --- the variables: M m inputs, then N n states, then the slacks
  std::size_t variable_count() const { return M_ * m_ + N_ * n_ + slack_count(); }
  std::size_t constraint_count() const { return N_ * n_ + slack_count() + move_rows_.size(); }
  std::size_t slack_count() const { return slacks_.size(); }
  /// u_j[i], j < M
  std::size_t input_variable(std::size_t j, std::size_t i) const { return j * m_ + i; }
  /// x_{j+1}[i], j < N
  std::size_t state_variable(std::size_t j, std::size_t i) const { return M_ * m_ + j * n_ + i; }
  /// The bounds of every variable: input_lower() and input_upper() for the inputs; for the
  /// states, with settings().state_bounds the plant's declared ranges, without -/+ no_bound.
  /// no_bound: the magnitude the solver reads as no bound (for the states, also a limit).
  void variable_bounds(std::span<double> lower, std::span<double> upper, double no_bound) const;
  /// The bounds of every constraint: 0 for the shooting equalities, the limits for the slacked
  /// rows, the moves' for the move rows (the first against previous_inputs()).
  void constraint_bounds(std::span<double> lower, std::span<double> upper, double no_bound) const;
  /// Sets each slack of `w` to what its limit needs at w's states: max(0, violation).
  void fit_slacks(std::span<double> w) const;
  /// The slacks of `w` above 1e-6 max(1, |limit|), and the largest (0 without slacks).
  std::size_t active_slacks(std::span<const double> w) const;
  double largest_slack(std::span<const double> w) const;

  // --- the objective
  double objective(std::span<const double> w) const;
  void objective_gradient(std::span<const double> w, std::span<double> gradient) const;

  // --- the constraints. Each integrates the intervals at w unless the last call did (at the
  // same w since forget_evaluation()), and throws (IntegrationError, naming where) when an
  // interval cannot be integrated.
  void constraints(std::span<const double> w, std::span<double> g);
  const std::vector<SparseEntry>& jacobian_structure() const { return jacobian_structure_; }
  void jacobian_values(std::span<const double> w, std::span<double> values);

  // --- the Hessian of the Lagrangian objective_factor f + multipliers^T g
  /// The objective's entries, then with HessianApproximation::exact each interval's curvature
  /// block (over x_j, then u_{min(j, M-1)}).
  const std::vector<SparseEntry>& hessian_structure() const { return hessian_structure_; }
  /// Integrates (and may throw) only with HessianApproximation::exact.
  void hessian_values(std::span<const double> w, double objective_factor,
                      std::span<const double> multipliers, std::span<double> values);

  /// Drops the integrated intervals kept for the next call: the problem's data changed.
  void forget_evaluation() { has_evaluation_ = false; }

 private:
  std::size_t move_of(std::size_t interval) const { return std::min(interval, M_ - 1); }
  double stage_weight(std::size_t j) const { return j + 1 == N_ ? settings_.terminal_weight : 1.0; }
  bool exact_hessian() const { return settings_.hessian == HessianApproximation::exact; }
  // Interval j depends on x_j (a variable from j = 1 on) and u_{move_of(j)}: its Hessian block
  // is over those, states first.
  std::size_t interval_states(std::size_t j) const { return j == 0 ? 0 : n_; }
  std::size_t interval_variable(std::size_t j, std::size_t c) const;

  // One side of a state's level limit at one node, relaxed by slack variable slack_variable(e):
  // row N n + e is x + s >= limit (lower) or x - s <= limit (upper).
  struct Slack {
    std::size_t state_variable = 0;
    double limit = 0.0;
    bool lower = false;
    double linear = 0.0;     ///< objective weight of s
    double quadratic = 0.0;  ///< of s^2
  };
  // Row N n + slacks + e: u_j[i] - u_{j-1}[i] within +/- max_rate (j = 0: u_0 against u_{-1}).
  struct MoveRow {
    std::size_t move = 0;
    std::size_t input = 0;
    double max_rate = 0.0;
  };
  std::size_t slack_variable(std::size_t e) const { return M_ * m_ + N_ * n_ + e; }
  void add_constraints();

  std::vector<SparseEntry> make_jacobian_structure() const;
  std::vector<SparseEntry> make_hessian_structure() const;
  // The target's terms (settings_.target_terms), added to the objective's value, gradient and
  // Hessian entries; the Hessian's positions are append_target_structure()'s, in its order.
  // Interval j >= M holds u_{M-1}, whose target term so counts N - M + 1 times.
  double target_move_count(std::size_t j) const { return j + 1 == M_ ? double(N_ - M_ + 1) : 1.0; }
  double target_objective(std::span<const double> w) const;
  void add_target_gradient(std::span<const double> w, std::span<double> gradient) const;
  void append_target_structure(std::vector<SparseEntry>& entries) const;
  void target_hessian_values(double objective_factor, std::span<double> values,
                             std::size_t& e) const;

  void integrate(std::span<const double> w);
  // The exact Hessian's block of interval j: from the second-order system with the plant's
  // analytic Jacobians, by differenced first-order integrations without them.
  void interval_curvature(std::size_t j, std::span<const double> w, std::span<const double> lambda);
  void weighted_sensitivities(std::size_t j, const double* z, std::span<const double> lambda,
                              double* g) const;
  void differenced_curvature(std::size_t j, std::span<const double> w,
                             std::span<const double> lambda);

  ShootingSettings settings_;
  const Plant& plant_;
  VariationalSystem system_;
  std::unique_ptr<Integrator> integrator_;
  // With HessianApproximation::exact: the second-order variational systems (weighted, and full
  // where the weighted one's forward adjoint does not come out at lambda) and their integrators.
  std::unique_ptr<SecondOrderVariationalSystem> weighted_system_, full_system_;
  std::unique_ptr<Integrator> weighted_integrator_, full_integrator_;
  std::size_t n_, m_, N_, M_;
  bool analytic_jacobians_;
  double t0_ = 0.0;
  std::vector<double> x0_, u_previous_, setpoints_, disturbances_, parameters_, input_lower_,
      input_upper_, target_state_, target_inputs_, terminal_matrix_, target_input_weight_;
  std::vector<Slack> slacks_;
  std::vector<MoveRow> move_rows_;
  // With HardConstraints::exact: the hard state limits, per state, that bound x_1 .. x_N.
  std::vector<double> state_lower_, state_upper_;
  std::vector<SparseEntry> jacobian_structure_, hessian_structure_;
  // The intervals integrated (values and sensitivities, one augmented state each) at
  // evaluated_at_.
  std::vector<double> evaluated_at_, intervals_;
  bool has_evaluation_ = false;
  // Work space of interval_curvature(): the adjoint's start, the two second-order intervals and
  // the weighted curvature.
  std::vector<double> adjoint_start_, weighted_interval_, full_interval_, curvature_;
  // Of differenced_curvature(): curvature_base_ holds the weighted sensitivities at the point
  // (first half) and at the perturbed one (second half).
  std::vector<double> perturbed_state_, perturbed_inputs_, perturbed_interval_, curvature_base_;
};

}  // namespace gs::detail
