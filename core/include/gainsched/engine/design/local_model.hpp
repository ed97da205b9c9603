#pragma once
// Local models at an operating point: the linearisation dx/dt ~ A dx + B du + Bd dd, the unit
// step response of one state to one input (of the linear model, exactly, or of the nonlinear
// plant, sampled), and a low-order process model fitted to it:
//   self-regulating  y(t) = K (1 - exp(-(t - theta)/tau)) for t > theta (FOPTD), fitted by the
//                    two-point method: t1, t2 where y reaches (1 - e^(-1/3)) K and (1 - e^(-1)) K,
//                    tau = 1.5 (t2 - t1), theta = t2 - tau (Smith 1972; Seborg et al., Process
//                    Dynamics and Control, section 7.2), K = y(horizon);
//   integrating      y(t) = k (t - theta) for large t: k the final slope, theta where that
//                    asymptote crosses zero (lags folded into the delay).
// An exactly first-order response gives back its K and tau to rounding.

#include <cstddef>
#include <functional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/plant.hpp"

namespace gs::design {

struct LinearModel {
  Eigen::MatrixXd a;   ///< df/dx, states x states
  Eigen::MatrixXd b;   ///< df/du, states x inputs
  Eigen::MatrixXd bd;  ///< df/dd, states x disturbances
};

/// A, B (analytic where the plant has them, else central differences) and Bd (differences).
LinearModel linearise(const Plant& plant, std::span<const double> state,
                      const OperatingConditions& conditions);

/// y(t) per unit of input step, from a steady state at t = 0, over [0, horizon].
struct UnitStepResponse {
  std::function<double(double)> value;
  double horizon = 0.0;
  double final_slope = 0.0;  ///< dy/dt at the horizon
};

/// The exact response of state `output` to a unit step of input `input` of the linear model,
/// through the matrix exponential of [[A, b], [0, 0]]. The horizon is 30 times the slowest
/// stable time constant of A, at least `min_horizon`. Throws gs::Error when A has an eigenvalue
/// with a positive real part (an unstable point has no step response to fit).
UnitStepResponse linear_step_response(const LinearModel& model, std::size_t output,
                                      std::size_t input, double min_horizon);

/// The nonlinear plant's response from `state` (a steady state of `conditions`) to a step of
/// input `input` by `step` (signed), sampled `samples` times over `horizon` with `options`'
/// integrator and interpolated linearly, divided by `step`.
UnitStepResponse nonlinear_step_response(const Plant& plant, const SteadyStateOptions& options,
                                         std::span<const double> state,
                                         const OperatingConditions& conditions, std::size_t output,
                                         std::size_t input, double step, double horizon,
                                         std::size_t samples);

enum class ResponseKind { self_regulating, integrating, none };

/// "self-regulating", "integrating", "none".
const char* to_string(ResponseKind kind);

struct ProcessModel {
  ResponseKind kind = ResponseKind::none;
  double gain = 0.0;           ///< K, or the integrating rate k (per unit of time)
  double time_constant = 0.0;  ///< tau (0 for an integrating model)
  double dead_time = 0.0;      ///< theta
  /// max |y - model| over the horizon, relative to max |y|.
  double fit_error = 0.0;
};

/// Fits the header's model to `response`. A response whose final slope times the horizon is above
/// 1e-6 of its final value is integrating; one that stays at zero is `none`.
ProcessModel fit_process_model(const UnitStepResponse& response);

}  // namespace gs::design
