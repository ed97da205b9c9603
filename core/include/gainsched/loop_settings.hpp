#pragma once
// Everything about a closed loop that is common to all its scenarios.

#include <cstddef>
#include <string>
#include <vector>

#include "gainsched/constraint.hpp"
#include "gainsched/measurement.hpp"
#include "gainsched/noise_distribution.hpp"

namespace gs {

/// Cost of step k: sum_j w_j (r_j - x_j)^2 + sum_i q_i (u_i,k - u_i,k-1)^2. The error uses the
/// state before the step (the true state: measurement noise that does not enter the state does
/// not enter the cost) and the setpoint in force at the step.
struct CostWeights {
  std::vector<double> setpoint_error;  ///< w, one per controlled variable
  std::vector<double> input_change;    ///< q, one per plant input
};

/// Measurement noise, per state. `enters_state` reproduces the reference implementation, where
/// the noisy value replaces the state the plant continues from; otherwise only the controller
/// sees it.
struct NoiseModel {
  NoiseDistribution distribution = NoiseDistribution::none;
  std::vector<double> scale;  ///< half-width (uniform) or standard deviation (gaussian), per state
  bool enters_state = false;
  bool active() const { return distribution != NoiseDistribution::none; }
};

struct LoopSettings {
  double dt = 1.0;
  std::vector<std::string> controlled_names;
  std::vector<std::size_t> controlled_states;
  CostWeights cost;
  NoiseModel noise;
  /// For step k < warmup_steps the loop applies warmup_inputs instead of the controller's.
  std::size_t warmup_steps = 0;
  std::vector<double> warmup_inputs;
  /// The inputs "applied" before step 0: u_{-1} of the input-change cost and of velocity forms.
  std::vector<double> initial_inputs;
  /// At step k a policy is shown, `age` steps back, the setpoint of step
  /// k - shown_setpoint_lag(age) (before step 0: the first setpoint). Empty means lag = age.
  /// The reference implementation shows {1, 3, 4}: one step late, and its older slots later still.
  std::vector<std::size_t> setpoint_lags;
  std::size_t shown_setpoint_lag(std::size_t age) const {
    if (setpoint_lags.empty())
      return age;
    if (age < setpoint_lags.size())
      return setpoint_lags[age];
    return setpoint_lags.back() + (age - setpoint_lags.size() + 1);
  }
  /// The reference implementation does not shift its measurement history during warm-up: after
  /// a warm-up step the older slots all repeat the latest measurement.
  bool warmup_repeats_history = false;
  /// A state leaving the physical range its plant declares (StateInfo::lower/upper) after an
  /// integration ends the episode as an IntegrationError. The reference's noise, which enters the
  /// state, pushes concentrations below zero, so its preset turns this off.
  bool check_state_ranges = true;
  /// Plant parameter values, one per plant parameter.
  std::vector<double> parameters;
  /// The plant's initial state (plant.initial_state, else the plant's defaults): where a
  /// model-based controller checks its own model (nmpc's settings.parameters). Empty outside an
  /// experiment.
  std::vector<double> initial_state;
  /// Dead time of each plant input, in control steps: step k integrates the plant with
  /// u_i,k-input_delay[i] (before step 0, `initial_inputs`). The controller, the input-change cost
  /// and the trajectory see the commanded u_k. Empty (or all zero) means no dead time.
  std::vector<std::size_t> input_delay;
  /// The experiment's `constraints:` (docs/constraints.md), with the indices of their variables
  /// resolved: what the loop measures every rollout against, and what a model-based controller
  /// (nmpc) plans within. Empty when none is declared.
  std::vector<Constraint> constraints;
  /// The experiment's `loop.measurements:` (docs/estimation.md): which states the controllers
  /// are given, through which sensors. Not declared: every state, ideally. A scenario or
  /// sub-episode may write its own over it (SubEpisode::measurements).
  Measurements measurements;
};

}  // namespace gs
