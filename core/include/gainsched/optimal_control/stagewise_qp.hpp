#pragma once
// A structured solver for the box-constrained stage-wise QP of one real-time iteration (one
// Gauss-Newton SQP step per control interval, as acados' RTI): what the `nmpc` controller's fast
// mode solves at every step. See docs/mpc.md#the-stage-wise-qp-solver.
//
//   minimise  sum_{k=0}^{N-1} [ 1/2 dx_k' Q_k dx_k + dx_k' S_k' du_k + 1/2 du_k' R_k du_k
//                               + q_k' dx_k + r_k' du_k ] + 1/2 dx_N' P_N dx_N + p_N' dx_N
//   subject to dx_{k+1} = A_k dx_k + B_k du_k + c_k,  dx_0 given,
//              lower_k <= du_k <= upper_k   (componentwise; infinite for no bound)
//
// Method: a primal active-set method on top of a Riccati recursion. Each iteration holds the
// inputs of the working set at their bounds and solves the remaining equality-constrained QP by
// one backward Riccati sweep over the free inputs (O(N (n + m)^3)) and one forward rollout. The
// step from the current (feasible) iterate towards that solution stops at the first bound it
// meets, which joins the working set, unless the new feedback law rolled out with its inputs
// clipped to the bounds (the clipped ones joining the working set) has a lower objective: that
// trial adds many bounds in one iteration, which the one-at-a-time step cannot. At a full step,
// every held input whose multiplier has the wrong sign is released. Chosen over a
// projected-Newton or interior-point method because:
// - the result is the QP's exact solution (the KKT conditions hold to rounding, not to a barrier
//   parameter), which is what makes one RTI step on a linear plant equal the converged solution;
// - it warm-starts: the working set starts from the previous solve's active set (shifted by one
//   stage between control intervals, shift_active_set()), which in closed loop rarely changes, so
//   most solves take one factorisation; an interior-point method takes 10 to 30 whatever its
//   start;
// - every iterate respects the input bounds and the objective never increases, so a solve
//   stopped by the iteration limit still returns applicable inputs;
// - it terminates: on a strictly convex problem a working set's solution, once left, is not
//   visited again, and max_iterations bounds the count whatever the degeneracy.
// The first iterate is the clipped rollout of the initial working set's feedback law, usually
// close to the right active set. A cold start costs about one iteration per few bounds that
// become active (docs/mpc.md#the-stage-wise-qp-solver has measurements).
//
// The split for real time: prepare() validates the data and factorises (the backward sweep, which
// does not depend on dx_0); solve() then needs only the forward rollout when the working set was
// right. Neither allocates: every workspace is sized by the constructor or resize().
//
// State and rate limits are not bounds here: the real-time iteration (real_time_iteration.hpp)
// puts them into the cost as piecewise quadratic penalties and searches over their pieces.
//
// One solver is not thread-safe; separate solvers are independent.

#include <cstddef>
#include <memory>
#include <span>
#include <string_view>

#include <Eigen/Core>

namespace gs {

/// N stages (control intervals), n states, m inputs; each at least 1.
struct StagewiseQpDimensions {
  std::size_t horizon = 0;
  std::size_t states = 0;
  std::size_t inputs = 0;
};

/// The data of stage k (k = 0 .. N-1), sized by StagewiseQp::resize(). Assigning a matrix of the
/// same size does not allocate; a different size is reported by the next prepare().
struct StagewiseQpStage {
  Eigen::MatrixXd state_hessian;    ///< Q_k, n x n, symmetric
  Eigen::MatrixXd cross_hessian;    ///< S_k, m x n
  Eigen::MatrixXd input_hessian;    ///< R_k, m x m, symmetric
  Eigen::VectorXd state_gradient;   ///< q_k, n
  Eigen::VectorXd input_gradient;   ///< r_k, m
  Eigen::MatrixXd state_jacobian;   ///< A_k, n x n
  Eigen::MatrixXd input_jacobian;   ///< B_k, n x m
  Eigen::VectorXd dynamics_offset;  ///< c_k, n
  Eigen::VectorXd input_lower;      ///< lower_k, m; -infinity for no bound (the default)
  Eigen::VectorXd input_upper;      ///< upper_k, m; +infinity for no bound (the default)
};

struct StagewiseQpSettings {
  /// Iterations (factorisations) per solve; 0 means 2 N m + 20, room for every bound to enter
  /// and leave the working set once.
  std::size_t max_iterations = 0;
  /// A bound leaves the working set when its multiplier is below -dual_tolerance times the size
  /// of the terms of its gradient (plus 1): rounding never makes it leave.
  double dual_tolerance = 1e-10;
};

enum class StagewiseQpStatus {
  solved,           ///< the KKT conditions hold
  iteration_limit,  ///< stopped at a feasible point that is not optimal
};

/// "solved" or "iteration limit".
std::string_view status_name(StagewiseQpStatus status);

struct StagewiseQpOutcome {
  StagewiseQpStatus status = StagewiseQpStatus::solved;
  std::size_t iterations = 0;     ///< Riccati factorisations, prepare()'s included
  std::size_t active_bounds = 0;  ///< input bounds in the final working set
  double objective = 0.0;         ///< the QP's objective at the solution
};

/// Where an input of the working set is held.
enum class BoundActivity : signed char { free, lower, upper };

class StagewiseQp {
 public:
  /// ConfigError when a dimension is 0.
  explicit StagewiseQp(StagewiseQpDimensions dimensions, StagewiseQpSettings settings = {});
  ~StagewiseQp();
  StagewiseQp(StagewiseQp&&) noexcept;
  StagewiseQp& operator=(StagewiseQp&&) noexcept;
  StagewiseQp(const StagewiseQp&) = delete;
  StagewiseQp& operator=(const StagewiseQp&) = delete;

  /// Sizes every matrix and workspace (the only call that allocates): the data are zero, the
  /// bounds infinite, the working set empty. ConfigError when a dimension is 0.
  void resize(StagewiseQpDimensions dimensions);
  const StagewiseQpDimensions& dimensions() const;
  StagewiseQpSettings& settings();

  // The problem's data, written by the caller before prepare() or solve().
  StagewiseQpStage& stage(std::size_t k);  ///< k < N
  const StagewiseQpStage& stage(std::size_t k) const;
  Eigen::MatrixXd& terminal_hessian();   ///< P_N, n x n, symmetric
  Eigen::VectorXd& terminal_gradient();  ///< p_N, n
  Eigen::VectorXd& initial_state();      ///< dx_0, n

  /// Checks the data and factorises for the current working set. ConfigError naming the stage
  /// and the matrix for a wrong size, a non-finite entry, crossed bounds, or a reduced Hessian
  /// R_k + B_k' P_{k+1} B_k (over the free inputs) that is not positive definite. Optional: a
  /// solve() after it reuses its factorisation, so between the two only initial_state() may
  /// change (the real-time split); a solve() without it prepares first.
  void prepare();
  /// Solves from the working set left by the last solve (or set through active_set()). The same
  /// ConfigErrors as prepare(). The solution below is feasible whatever the status.
  StagewiseQpOutcome solve();

  // The solution of the last solve().
  const Eigen::VectorXd& state(std::size_t k) const;  ///< dx_k, k <= N
  const Eigen::VectorXd& input(std::size_t k) const;  ///< du_k, k < N
  /// lambda_k, k <= N: the multiplier of the dynamics into dx_k (lambda_0: the gradient of the
  /// optimal objective with respect to dx_0), so that at the solution
  /// R_k du_k + S_k dx_k + r_k + B_k' lambda_{k+1} = input_lower_multiplier(k) -
  /// input_upper_multiplier(k).
  const Eigen::VectorXd& costate(std::size_t k) const;
  const Eigen::VectorXd& input_lower_multiplier(std::size_t k) const;  ///< >= 0, k < N
  const Eigen::VectorXd& input_upper_multiplier(std::size_t k) const;  ///< >= 0, k < N

  /// The working set, row k (k < N) holding stage k's m inputs: the active set of the last solve,
  /// the start of the next one (the warm start). Writable; entries whose bound is infinite are
  /// taken as free, an input with equal bounds is always held.
  std::span<BoundActivity> active_set();
  /// Cold start: every input free.
  void clear_active_set();
  /// Between control intervals: stage k takes stage k+1's row, the last stage keeps its own.
  void shift_active_set();

 private:
  struct Workspace;
  std::unique_ptr<Workspace> w_;
};

}  // namespace gs
