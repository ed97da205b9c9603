#pragma once
// Optimal control of a plant model over N control intervals by direct multiple shooting, solved
// with Ipopt: what the `nmpc` controller solves at every step and `analyze optimal` once per
// sub-episode. See docs/mpc.md.
//
// Decision variables: the inputs u_0 .. u_{M-1} (M = control horizon; interval j >= M holds
// u_{M-1}) and the states x_1 .. x_N at the shooting nodes; x_0 is given. Constraints:
// x_{j+1} = F(x_j, u_j, d_j) for every interval, F the model integrated over dt by the
// framework's integrator, its derivatives from the variational equations. Objective, the loop's
// own cost from the state after the first step on:
//   sum_{j=1..N} c_j sum_k w_k (r_{j,k} - x_j[s_k])^2 + sum_{j=0..M-1} sum_i q_i (u_{j,i} -
//   u_{j-1,i})^2
// with c_j = 1 except c_N = terminal_weight, and u_{-1} the inputs applied before.
//
// Declared constraints (ShootingSettings::constraints, docs/mpc.md#constraints): state level
// limits on x_1 .. x_N, each side of each node relaxed by a slack s >= 0 (x + s >= min,
// x - s <= max) charged in the objective, or with HardConstraints::exact a hard limit as a bound
// on x; input level limits as tighter input bounds; input rate limits as the linear move
// constraints |u_j - u_{j-1}| <= max_rate (j = 0 against u_{-1}). The slacks come after the
// states in the decision variables, so without constraints the problem is the one above.
//
// One solver is not thread-safe. MUMPS, Ipopt's linear solver here, is not thread-safe either,
// so solves of different solvers are serialised by a process-wide lock: each result depends on
// its own data alone, whatever the thread count.

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gainsched/constraint.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"

namespace gs {

class ConfigNode;

/// The Hessian of the Lagrangian Ipopt is given (docs/mpc.md#hessian).
enum class HessianApproximation {
  /// The objective's alone (constant, positive semi-definite): the constraints' curvature left
  /// out, a Gauss-Newton step.
  gauss_newton,
  /// Ipopt's limited-memory quasi-Newton (L-BFGS) approximation of the whole Lagrangian's.
  limited_memory,
  /// The whole Lagrangian's: the objective's plus, for each shooting interval, the curvature of
  /// lambda^T F(x_j, u_j), from second-order sensitivities integrated with the first-order ones
  /// (one integration per interval); for a plant without analytic Jacobians, by forward
  /// differences of the first-order sensitivities (docs/mpc.md#the-hessian).
  exact,
  /// `auto`: Gauss-Newton first; a solve that does not converge with it within
  /// kAutoGaussNewtonIterations iterations (or fails) is solved again from the same start with
  /// the exact Hessian and the settings' max_iterations, and so are the kAutoExactSolves solves
  /// after it (until guess_constant()), before Gauss-Newton is tried again
  /// (docs/mpc.md#the-hessian).
  automatic,
};

/// The Gauss-Newton attempt's iteration limit under HessianApproximation::automatic: a converging
/// Gauss-Newton solve of the paper's CSTR takes 3 or 4, a stalled one runs to any limit.
inline constexpr std::size_t kAutoGaussNewtonIterations = 15;
/// Under HessianApproximation::automatic, the solves after a fallback that use the exact Hessian.
inline constexpr std::size_t kAutoExactSolves = 10;

/// `gauss_newton`, `exact`, `limited_memory` or `auto`; ConfigError at the node otherwise.
HessianApproximation parse_hessian_approximation(const ConfigNode& node);

/// How a hard state limit enters the problem (docs/mpc.md#constraints).
enum class HardConstraints {
  /// A slack with the exact L1 penalty constraint_penalty: the limit is met exactly whenever the
  /// problem can meet it and the penalty exceeds the limit's multiplier, and a state that noise
  /// pushed past it never makes the problem infeasible.
  penalty,
  /// A bound on the predicted states: truly hard, and infeasible when x_1 cannot be brought
  /// within it.
  exact,
};

/// `penalty` or `exact`; ConfigError at the node otherwise.
HardConstraints parse_hard_constraints(const ConfigNode& node);

struct ShootingSettings {
  std::size_t horizon = 20;                    ///< N, control intervals
  std::size_t control_horizon = 0;             ///< M <= N free moves; 0 means N
  double dt = 1.0;                             ///< control interval, in the plant's time unit
  std::vector<std::size_t> controlled_states;  ///< s_k, the tracked states
  std::vector<double> setpoint_error;          ///< w_k, one per tracked state
  std::vector<double> input_change;            ///< q_i, one per input
  double terminal_weight = 1.0;                ///< c_N
  bool state_bounds = false;  ///< keep x_j within the plant's declared physical ranges
  /// Adds the steady-state target's terms (docs/mpc.md#terminal-cost-and-target):
  /// (x_N - x_s)' P (x_N - x_s) + sum_{j=0..N-1} sum_i rho_i (u_{j,i} - u_{s,i})^2, with x_s,
  /// u_s, P and rho the solver's target_state(), target_inputs(), terminal_matrix() and
  /// target_input_weight(). Off: the objective above, unchanged.
  bool target_terms = false;
  IntegratorSettings integrator;
  std::size_t max_iterations = 100;  ///< Ipopt's max_iter
  double tolerance = 1e-8;           ///< Ipopt's tol
  double max_solve_seconds = 0.0;    ///< Ipopt's max_cpu_time; 0 for none
  HessianApproximation hessian = HessianApproximation::exact;
  /// Limits on states and inputs (kind output is left out: the model does not predict outputs).
  std::vector<Constraint> constraints;
  HardConstraints hard_constraints = HardConstraints::penalty;
  /// rho_h: a hard limit's slack s costs rho_h s per node.
  double constraint_penalty = 1e4;
  /// rho_s: a soft limit's slack costs rho_s (s + s^2) per node.
  double soft_constraint_penalty = 1e2;
};

enum class SolveStatus { solved, iteration_limit, time_limit, failed };

/// "solved", "iteration limit", "time limit" or "failed".
std::string_view status_name(SolveStatus status);

/// Ipopt's ApplicationReturnStatus `code` by name and meaning, e.g. "Ipopt status
/// Invalid_Number_Detected (-13): a NaN or an infinity in the problem's functions or derivatives";
/// the one place Ipopt's statuses become text.
std::string ipopt_status_text(int code);

struct SolveOutcome {
  SolveStatus status = SolveStatus::failed;
  std::size_t iterations = 0;
  double objective = 0.0;
  /// Ipopt's final (unscaled) optimality measures.
  double dual_infeasibility = 0.0;
  double constraint_violation = 0.0;
  double complementarity = 0.0;
  /// Ipopt's return status (ipopt_status_text) and, for a failed solve, why its last failed
  /// evaluation failed ("the plant's derivatives were not finite at t = ..."); or the
  /// exception that ended the solve.
  std::string message;
  /// HessianApproximation::automatic: the Gauss-Newton attempt failed and the exact Hessian
  /// solved (or tried to); iterations counts both attempts. (A solve of the kAutoExactSolves
  /// after it, exact at once, is not a fallback.)
  bool exact_fallback = false;
};

/// ConfigError, with the plant's reason, when `model` has no derivatives (a plant with its own
/// solver, own_solver_plant.hpp): what ShootingSolver checks first, for callers that refuse
/// such a plant before they make one.
void refuse_without_derivatives(const Plant& model);

class ShootingSolver {
 public:
  /// `model` must outlive the solver. ConfigError when the settings do not fit the model or the
  /// model has no derivatives.
  ShootingSolver(const Plant& model, ShootingSettings settings);
  ~ShootingSolver();
  ShootingSolver(const ShootingSolver&) = delete;
  ShootingSolver& operator=(const ShootingSolver&) = delete;

  const ShootingSettings& settings() const;
  std::size_t horizon() const;
  std::size_t control_horizon() const;

  // The problem's data, written by the caller before solve(); sized at construction.
  double& start_time();                 ///< t of x_0
  std::span<double> initial_state();    ///< x_0 (n)
  std::span<double> previous_inputs();  ///< u_{-1} (m)
  std::span<double> setpoints();        ///< row j (j = 0..N-1): r_{j+1}, one per tracked state
  std::span<double> disturbances();     ///< row j: d held over interval j
  std::span<double> parameters();       ///< p (the model's defaults at construction)
  std::span<double> input_lower();      ///< row j (j < M): bounds of u_j (the plant's at start)
  std::span<double> input_upper();
  // With settings().target_terms (zero otherwise, and unused):
  std::span<double> target_state();         ///< x_s (n)
  std::span<double> target_inputs();        ///< u_s (m)
  std::span<double> terminal_matrix();      ///< P (n x n, row-major, symmetric)
  std::span<double> target_input_weight();  ///< rho (m)

  /// The solution of the last successful solve(), and the start of the next one.
  std::span<double> inputs();  ///< row j: u_j (M x m)
  std::span<double> states();  ///< row j: x_{j+1} (N x n)
  /// Bound multipliers of the inputs at the last solution (z_L, z_U of Ipopt), M x m.
  std::span<const double> input_lower_multipliers() const;
  std::span<const double> input_upper_multipliers() const;

  /// Slacks of the last solution above 1e-6 max(1, |limit|): limits the plan does not meet.
  std::size_t active_slacks() const;
  /// The largest slack of the last solution (0 without slacks).
  double largest_slack() const;

  /// The initial guess: every input u_{-1}, every state x_0.
  void guess_constant();
  /// The initial guess from the last solution shifted by `steps` intervals, the last repeated.
  void guess_shifted(std::size_t steps = 1);

  /// Solves from the current guess. On success, inputs() and states() hold the solution; on any
  /// other status they keep the guess. Never throws for a failed solve: the outcome says.
  SolveOutcome solve();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gs
