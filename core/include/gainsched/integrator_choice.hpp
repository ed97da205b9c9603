#pragma once
// The integrator a model-based controller (nmpc) or the optimal bound integrates its model with,
// chosen from the plant unless the user names one (docs/mpc.md#the-integrator-of-the-model).
//
// The rule: the eigenvalues of df/dx at the operating point the model starts from give the
// spectral radius rho. An explicit Runge-Kutta pair is stable only while h |lambda| stays inside
// its stability region, which reaches about 3.3 along the negative real axis for Dormand-Prince
// 5(4); over one control interval dt it therefore needs at least rho dt / 3.3 steps however
// loose its tolerance. Where that floor exceeds kStiffStepFloor steps per interval the
// stability limit, not the accuracy, sets the cost, and BDF (cvode_bdf) is chosen; otherwise the
// explicit pair: the loop's own method when it is one, else dp45. The tolerances and step limit
// are the loop's. The choice is made once, at the start, and so is the same on every thread.

#include <span>
#include <string>

#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"

namespace gs {

class ConfigNode;

/// Along the negative real axis, Dormand-Prince 5(4)'s stability region ends at h lambda = -3.31.
inline constexpr double kExplicitStabilityBoundary = 3.3;
/// Stability-limited explicit steps per control interval beyond which BDF is chosen.
inline constexpr double kStiffStepFloor = 200.0;

/// What the model's integrator is: chosen (`auto`, the default) or forced (`method:` named).
struct ModelIntegratorSettings {
  bool automatic = true;
  /// Forced: the method and its settings. Automatic: the tolerances and max_steps to use (the
  /// loop's unless given), the method left to the rule.
  IntegratorSettings settings;
};

/// The loop's integrator `loop` under `integrator: auto`, `integrator: {rtol: .., atol: ..,
/// max_steps: ..}` or `{method: auto, ..}` (automatic, the given keys over the loop's), or
/// `{method: <name>, ..}` (forced, as parse_integrator_settings reads it). ConfigError at the node
/// otherwise.
ModelIntegratorSettings parse_model_integrator_settings(const ConfigNode& node,
                                                        const IntegratorSettings& loop);

struct IntegratorChoice {
  IntegratorSettings settings;
  bool automatic = true;             ///< chosen by the rule (else forced)
  double spectral_radius = 0.0;      ///< rho of df/dx at the operating point (1/time)
  double stiffness_ratio = 0.0;      ///< max |Re lambda| / min |Re lambda| over Re lambda != 0
  double explicit_step_floor = 0.0;  ///< rho dt / kExplicitStabilityBoundary
  bool stiff = false;                ///< explicit_step_floor > kStiffStepFloor
};

/// Applies the rule above to `plant` at state x under `held` (forced settings are returned as
/// they are, with the measures still computed). `loop` is the loop's integrator.
/// `loop` is the loop's integrator, whose method is kept when the plant is not stiff and it is a
/// non-stiff one (dp45, dopri5, arkode_erk, cvode_adams).
IntegratorChoice choose_model_integrator(const Plant& plant, std::span<const double> x,
                                         const PlantInputs& held, double dt,
                                         const IntegratorSettings& loop,
                                         const ModelIntegratorSettings& model);

/// "dp45 (auto: rho dt / 3.3 = 1.2 explicit steps per interval)" or "cvode_bdf (forced)".
std::string describe(const IntegratorChoice& choice);

}  // namespace gs
