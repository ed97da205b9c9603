#pragma once
// Operating points by inverse steady state: the inputs, and the steady state, at which chosen
// states rest at chosen values.
//
// With controlled states c_1..c_m, each paired with a manipulated input, and every other input,
// the disturbances and the parameters held, the unknowns z = (x, u_m) solve the square system
//     f(x, u) = 0          (n equations: a steady state)
//     x_c - r  = 0          (m equations: the controlled states at their setpoints)
// by Newton's method on its Jacobian J = [A B_m; E 0] (A = df/dx, B_m the paired columns of
// df/du, E picks the controlled states), analytic where the plant has it (plant_derivatives.hpp).
// Steps are halved until the scaled residual decreases and the state stays finite. J is singular
// where a steady-state gain of the pairing vanishes (dCb/dTc at the maximum of Cb on the paper's
// CSTR): such a point is reported as singular, not solved. A solution whose inputs leave their
// bounds is reported as such, with the input and bound, never returned as found.
//
// Continuation: along a grid of one setpoint, each point starts from its solved neighbour; a
// point Newton cannot reach from there is approached in halved sub-steps of the setpoint, and when
// that fails too the report says how far the branch went.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/plant.hpp"

namespace gs::design {

/// What is held where, and by what.
struct OperatingPointProblem {
  std::vector<std::size_t> controlled;   ///< state indices c_1..c_m
  std::vector<std::size_t> manipulated;  ///< input indices, one per controlled state (the pairing)
  /// Every input (the manipulated ones: a first guess only), disturbances and parameters.
  OperatingConditions held;
};

struct NewtonOptions {
  /// Converged when max_i |f_i| / max(1, |x_i|) and max_j |x_cj - r_j| / max(1, |r_j|) are at most
  /// this.
  double tolerance = 1e-13;
  std::size_t max_iterations = 60;
  /// A converged point whose Jacobian's reciprocal condition number (LU estimate, after scaling
  /// each row and column to unit infinity norm) is below this is singular.
  double singular_rcond = 1e-10;
  /// Halvings of the setpoint step tried by the continuation before giving a point up.
  std::size_t max_step_halvings = 20;
};

enum class OperatingPointStatus {
  found,
  outside_bounds,  ///< the solution needs an input outside its bounds
  singular,        ///< the Jacobian is singular there (a steady-state gain vanishes)
  not_converged,   ///< Newton found no solution from its start
};

/// "found", "outside bounds", "singular", "not converged".
const char* to_string(OperatingPointStatus status);

struct OperatingPoint {
  std::vector<double> targets;  ///< r, one per controlled state
  OperatingPointStatus status = OperatingPointStatus::not_converged;
  std::vector<double> state;   ///< the steady state (where Newton stopped when not found)
  std::vector<double> inputs;  ///< every input
  double residual = 0.0;       ///< the scaled residual of NewtonOptions::tolerance
  std::size_t iterations = 0;
  double reciprocal_condition = 0.0;  ///< of the scaled Jacobian at `state`
  std::string problem;                ///< why it is not found (empty when it is)
  bool found() const { return status == OperatingPointStatus::found; }
};

/// Newton from (state_guess, the manipulated entries of input_guess). Throws ConfigError when
/// the problem is not square or names a state or input twice.
OperatingPoint solve_operating_point(const Plant& plant, const OperatingPointProblem& problem,
                                     std::span<const double> targets,
                                     std::span<const double> state_guess,
                                     std::span<const double> input_guess,
                                     const NewtonOptions& options);

/// The operating points at targets = base_targets with entry `scheduled` set to each value of
/// `grid` (ascending or descending), by continuation from `start`, a solved point (for instance
/// one at the forward steady state of the nominal inputs): the grid is walked from the value
/// nearest start's outward both ways. Results are in grid order.
std::vector<OperatingPoint> continue_operating_points(
    const Plant& plant, const OperatingPointProblem& problem, std::span<const double> base_targets,
    std::size_t scheduled, const std::vector<double>& grid, const OperatingPoint& start,
    const NewtonOptions& options);

}  // namespace gs::design
