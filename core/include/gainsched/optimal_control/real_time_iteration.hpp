#pragma once
// The real-time iteration (RTI) of the `nmpc` controller's `mode: real_time` (docs/mpc.md#modes):
// one Gauss-Newton SQP step per control interval on the previous plan shifted by one interval,
// as acados' RTI, with the QP solved by gs::StagewiseQp (stagewise_qp.hpp).
//
// The problem is ShootingSolver's (shooting_solver.hpp, the same ShootingSettings, the same
// objective: the loop's tracking and input-move cost), by direct multiple shooting over the plan
// x_1 .. x_N, u_0 .. u_{N-1} around a linearisation state xbar_0. Each interval is integrated
// with its sensitivities (the variational equations), which give A_k, B_k and the gap
// c_k = F(xbar_k, ubar_k) - xbar_{k+1}; the Hessian is the objective's (Gauss-Newton). The
// input-move cost couples u_k and u_{k-1}: the QP's state is x augmented with u_{k-1}, so u_{-1}
// enters through dx_0 like the measured state.
//
// The preparation/feedback split. prepare() integrates and factorises for the coming step, before
// its measurement exists (after the previous input was applied); feedback() then takes the
// measured x_0 and u_{-1}, solves the QP from the prepared factorisation (a forward rollout when
// the active set is right), takes the full step and returns; its latency is that of the QP
// alone. A changed setpoint or input bound between the two only refactorises (no integration).
//
// Declared constraints (ShootingSettings::constraints, docs/mpc.md#constraints): input level
// limits tighten the input bounds; every side of a state limit (on x_1 .. x_N) and of a rate
// limit (on u_k - u_{k-1}, u_{-1} the inputs applied) is a penalty in the QP's cost, the exact
// L1 penalty (constraint_penalty; soft state limits soft_constraint_penalty (s + s^2)) with its
// kink rounded over 1e-6 max(1, |limit|), so that the cost is piecewise quadratic: feedback()
// solves the QP with the pieces of the last solution (shifted) and again until its solution lies
// in the pieces it was solved with. The move applied meets a rate limit exactly.
//
// Not handled: a control horizon shorter than the horizon, state bounds and exact state limits
// (state_bounds, hard_constraints: exact; ConfigError at construction). Neither prepare() nor
// feedback() allocates. One object is not thread-safe; separate objects are independent.

#include <cstddef>
#include <memory>
#include <span>

#include "gainsched/optimal_control/shooting_solver.hpp"
#include "gainsched/optimal_control/stagewise_qp.hpp"
#include "gainsched/plant.hpp"

namespace gs {

/// What one feedback() did.
struct RealTimeFeedback {
  StagewiseQpStatus qp_status = StagewiseQpStatus::solved;
  std::size_t qp_iterations = 0;  ///< the QP's factorisations (StagewiseQpOutcome::iterations)
  bool refactorised = false;      ///< the setpoints or bounds changed since prepare()
  double step_size = 0.0;         ///< max |du_k|, |dx_k| of the step taken
  /// max |du_k| relative to its input's range (upper - lower; 1 + |u| for an unbounded input):
  /// how far the linearisation was from this feedback's solution.
  double input_step = 0.0;
};

/// With declared limits, what the last feedback() did with their penalties (RealTimeFeedback's
/// layout is the SDK's: these are apart from it).
struct RealTimePenalties {
  /// The QP solved again because its solution left the pieces of the penalties its cost held
  /// (each a refactorisation).
  std::size_t rounds = 0;
  /// The limits the plan leaves unmet by more than the penalty's rounding
  /// (1e-6 max(1, |limit|)): active slacks.
  std::size_t active_slacks = 0;
};

/// Seconds spent in the last prepare() and feedback(), by part.
struct RealTimeTimings {
  double integration = 0.0;     ///< the N intervals with their sensitivities
  double qp_preparation = 0.0;  ///< the QP's data and its factorisation
  double feedback = 0.0;        ///< feedback(), whole
};

class RealTimeIteration {
 public:
  /// `model` must outlive the object. ConfigError when the settings do not fit the model (as
  /// ShootingSolver), the model has no derivatives, the control horizon is shorter than the
  /// horizon, or state_bounds is set.
  RealTimeIteration(const Plant& model, ShootingSettings settings);
  ~RealTimeIteration();
  RealTimeIteration(const RealTimeIteration&) = delete;
  RealTimeIteration& operator=(const RealTimeIteration&) = delete;

  const ShootingSettings& settings() const;
  std::size_t horizon() const;

  // The problem's data, as ShootingSolver's accessors of the same names (control horizon = N).
  double& start_time();                 ///< t of x_0, the time prepare() linearises for
  std::span<double> initial_state();    ///< x_0, read by feedback()
  std::span<double> previous_inputs();  ///< u_{-1}, read by prepare() and feedback()
  std::span<double> setpoints();
  std::span<double> disturbances();
  std::span<double> parameters();
  std::span<double> input_lower();
  std::span<double> input_upper();

  /// The plan: row j of inputs() is u_j, of states() x_{j+1}; linearisation_state() is xbar_0.
  std::span<double> inputs();
  std::span<double> states();
  std::span<double> linearisation_state();

  /// The plan from scratch: every input u_{-1}, every state (and xbar_0) x_0; a cold QP start.
  void guess_constant();
  /// Between control intervals: the plan one interval on (xbar_0 = x_1, the last input repeated,
  /// x_N re-predicted by the next prepare() from x_{N-1} and u_{N-1}), and the QP's active set.
  void shift();

  /// Linearises at the plan: integrates every interval with its sensitivities from start_time(),
  /// builds the QP and factorises it. IntegrationError (naming the interval) when an interval
  /// cannot be integrated; ConfigError from the QP when its data are not finite.
  void prepare();
  /// The feedback for initial_state() and previous_inputs(): solves the prepared QP and takes the
  /// full step, so that inputs() row 0 is the input to apply (within the input bounds) and the
  /// plan the new linearisation point (xbar_0 = x_0). Needs a prepare() since the last feedback.
  RealTimeFeedback feedback();

  const RealTimeTimings& timings() const;
  const RealTimePenalties& penalties() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gs
