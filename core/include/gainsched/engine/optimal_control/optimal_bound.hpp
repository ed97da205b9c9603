#pragma once
// The optimal bound of a scenario: open-loop optimal control of each of its sub-episodes with
// full knowledge of the setpoints and disturbances, noise off: the lowest total cost any
// controller could reach on it (`gainsched analyze optimal`, docs/mpc.md).
//
// Each sub-episode is one multiple-shooting problem over all its steps (ShootingSolver, terminal
// weight 0: the loop never charges the state after the last step), with the loop's warm-up
// inputs fixed. The cost reported is not Ipopt's objective but the loop's: the optimal inputs
// replayed through a ClosedLoop with the experiment's own integrator, exactly as `simulate` of an
// `open_loop` controller replays them.
//
// The experiment's constraints (LoopSettings::constraints) are in every problem, soft ones as
// hard: the bound is the lowest cost of a controller that respects every declared limit. By
// default the state limits are bounds on the predicted states (HardConstraints::exact), so the
// replay violates none beyond Ipopt's bound relaxation (1e-8 relative, docs/mpc.md).

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/integrator_choice.hpp"
#include "gainsched/optimal_control/prescribed_inputs.hpp"
#include "gainsched/optimal_control/shooting_solver.hpp"

namespace gs {

class Experiment;

struct OptimalBoundSettings {
  std::size_t max_iterations = 3000;
  double tolerance = 1e-10;
  bool state_bounds = false;
  HessianApproximation hessian = HessianApproximation::exact;
  HardConstraints hard_constraints = HardConstraints::exact;
  double constraint_penalty = 1e4;  ///< with HardConstraints::penalty
  /// The model's integrator; absent: chosen by the rule of gainsched/integrator_choice.hpp at
  /// each sub-episode's initial state, with the experiment's tolerances.
  std::optional<ModelIntegratorSettings> integrator;
  /// Inputs (index, value) held at a value over every step after the warm-up: the bound of a
  /// loop that manipulates only the others (as a controller's `held_inputs` holds them).
  std::vector<std::pair<std::size_t, double>> held_inputs;
  /// Besides the constant guess (every input u_{-1}, every state x_0), start Ipopt from each
  /// steady-state branch of the setpoints: the candidates of SteadyStateTargetSolver for the
  /// first setpoint, followed along the schedule (each new setpoint's steady state solved from
  /// the previous one), every step guessed at its setpoint's steady state. A non-convex problem
  /// (a steady-state map with a maximum) has a local optimum per branch; the lowest objective
  /// wins, and a start other than the constant guess only where it is lower by more than 1e-6
  /// relative (so a problem with one optimum keeps the constant guess's solution, bit for bit).
  bool steady_state_starts = true;
};

struct OptimalBound {
  InputSequence inputs;
  Trajectory trajectory;                      ///< the replay: simulate's columns
  EpisodeResult cost;                         ///< of the replay
  std::vector<SolveOutcome> solves;           ///< one per sub-episode
  std::vector<IntegratorChoice> integrators;  ///< the model's integrator, one per sub-episode
  /// Which start won, one per sub-episode: "constant" or "steady state k of K" (K the branches
  /// of the first setpoint's steady states followed along the whole schedule, k in the order
  /// SteadyStateTargetSolver::candidates gives them).
  std::vector<std::string> starts;
  std::vector<std::size_t> start_count;  ///< the starts Ipopt was run from, one per sub-episode
};

/// ConfigError when the experiment's bound cannot be computed at all: the loop has input dead
/// time (not modelled), the plant has no derivatives (a plant with its own solver) or no input
/// (nothing to optimise: its one trajectory is `simulate` of an `open_loop` with `inputs: {}`).
/// What optimal_bound() checks first, for callers that refuse before they start.
void check_optimal_bound_problem(const Experiment& experiment);
/// As above, and ConfigError when a sub-episode of `scenario` makes a problem of more than
/// limits::optimal_bound_variables decision variables (steps x (states + inputs)): checked
/// before anything is allocated for it.
void check_optimal_bound_problem(const Experiment& experiment, const Scenario& scenario);

/// ConfigError as check_optimal_bound_problem(experiment, scenario); gs::Error naming the
/// sub-episode and Ipopt's status (by name, and what made it fail when that is known) when a
/// sub-episode's problem is not solved.
OptimalBound optimal_bound(const Experiment& experiment, const Scenario& scenario,
                           const OptimalBoundSettings& settings = {});

}  // namespace gs
