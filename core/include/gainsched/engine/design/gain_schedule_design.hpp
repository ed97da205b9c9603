#pragma once
// A gain schedule designed from the model of an experiment: operating points along a grid of one
// setpoint (operating_points.hpp), the local model and a fitted process model of every loop there
// (local_model.hpp), gains by a tuning rule (tuning_rules.hpp) in the PID layer's conventions, a
// closed-loop check of each local design, and the `gain_table` controller that tabulates them.
//
// The pairing, the PID options (form, tau_i_offset, parameterisation) and the gain bounds are
// those of an existing controller of the experiment whose settings have `loops:` (a pid, cirl or
// gain_table). The table is scheduled on a setpoint; the other controlled variables are held at
// values the request gives.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "gainsched/engine/design/local_model.hpp"
#include "gainsched/engine/design/operating_points.hpp"
#include "gainsched/engine/design/tuning_rules.hpp"
#include "gainsched/error.hpp"
#include "gainsched/pid_law.hpp"
#include "gainsched/pid_settings.hpp"

namespace gs {
class Experiment;
}

namespace gs::design {

/// The "optimise locally" rule: after the tuning rule, every loop's gains at a point are tuned
/// together by an optimizer plugin on that point's closed-loop check (the step scenario below,
/// without noise, costed by the loop's own cost), starting from the rule's gains, within the
/// table's bounds.
struct LocalOptimisation {
  std::string optimizer;        ///< plugin name or path
  std::string settings = "{}";  ///< its settings, YAML
  /// The budget at each point; 0: evaluations_per_gain per gain searched.
  std::size_t evaluations = 0;
  /// The design seed: point p searches with derive_seed(seed, {p}), so that no two points draw
  /// the same samples.
  std::uint64_t seed = 0;
  /// Weight w of the smoothness term added to each candidate's check cost: w times the rule's
  /// check cost at the point times the sum over the gains of ((g - g_prev) / s)^2, g_prev the
  /// previous breakpoint's final gain and s = max(|g_prev|, 1 % of the gain's bound width).
  /// 0: none.
  double smoothness = 0.0;
};

/// Per gain searched, the default budget of each point's search, and DE's and PSO's default
/// population per gain when their settings give none.
inline constexpr std::size_t kEvaluationsPerGain = 100;
inline constexpr std::size_t kPopulationPerGain = 5;

enum class Verdict { passed, warning, failed };
const char* to_string(Verdict verdict);

/// What makes a breakpoint's verdict a warning or a failure (docs/gain-scheduling.md#verdicts).
struct VerdictThresholds {
  double overshoot_warning = 25.0;  ///< percent of the check's step
  double overshoot_failed = 100.0;
  double final_error_warning = 0.02;  ///< |final error| / step (the 2 % settling band)
  double final_error_failed = 0.1;
  double fit_error_warning = 0.1;  ///< the model fit's max |y - model| / max |y|
  double fit_error_failed = 0.5;
  /// The scheduled loop's |K| (or integrating rate) below this fraction of the largest on the
  /// grid: near a fold, where the gain changes sign.
  double gain_fraction_warning = 0.25;
};

/// The keys of --threshold KEY=VALUE, in VerdictThresholds' order.
const std::vector<std::string>& verdict_threshold_names();
/// Sets the threshold `name` (ConfigError naming the valid keys for another).
void set_verdict_threshold(VerdictThresholds& thresholds, const std::string& name, double value);

/// The check window: 10 (tau + theta) / dt control steps after the setpoint step, tau and theta
/// the scheduled loop's fitted time constant (0 when integrating) and the rule's dead time,
/// bounded to [kMinCheckSteps, kMaxCheckSteps].
inline constexpr double kCheckWindowTimeConstants = 10.0;
inline constexpr std::size_t kMinCheckSteps = 20;
inline constexpr std::size_t kMaxCheckSteps = 2000;
std::size_t check_window_steps(double time_constant, double dead_time, double dt);

struct DesignRequest {
  std::string controller;    ///< the experiment's controller giving the pairing and conventions
  std::string schedule_on;   ///< a controlled variable: the setpoint the table is scheduled on
  std::vector<double> grid;  ///< its values, strictly increasing: the breakpoints
  std::map<std::string, double> at;  ///< the setpoints of the other controlled variables
  TuningRule rule = TuningRule::simc_pi;
  std::optional<double> tau_c;      ///< per loop the same; default: each loop's theta
  bool nonlinear_response = false;  ///< fit to the nonlinear plant's step response
  std::string table_name;           ///< the written controller's name
  /// Setpoint step of each closed-loop check, as a fraction of the grid spacing (of the grid's
  /// span for a one-point grid, of max(1, |value|) then).
  double check_step = 0.5;
  /// Control steps of each check after the setpoint step; 0: check_window_steps().
  std::size_t check_steps = 0;
  std::optional<LocalOptimisation> optimise;
  VerdictThresholds thresholds;
};

/// Everything the operating-point search needs, resolved against the experiment.
struct OperatingPointSetup {
  OperatingPointProblem problem;
  std::vector<double>
      base_targets;           ///< per controlled variable (the scheduled one: its first grid value)
  std::size_t scheduled = 0;  ///< index into problem.controlled
  std::vector<PidLoopSettings> loops;  ///< the controller's loops, in its order
  PidOptions options;
  bool normalised = false;
  OperatingPoint start;  ///< solved at the forward steady state of the experiment's inputs
};

/// Resolves `request` (ConfigError naming the option and the valid values for a bad one).
OperatingPointSetup operating_point_setup(const Experiment& experiment,
                                          const DesignRequest& request);

/// The operating points of `request` over its grid.
std::vector<OperatingPoint> operating_points(const Experiment& experiment,
                                             const DesignRequest& request);

struct LoopCheck {
  bool ran = false;
  std::string problem;  ///< why it did not run or failed
  double step = 0.0;    ///< the setpoint step
  double overshoot_percent = 0.0;
  double settling_time = 0.0;  ///< NaN when it does not settle
  double final_error = 0.0;    ///< relative to the step
  std::size_t steps = 0;       ///< the window: control steps after the setpoint step
};

struct LoopDesign {
  std::string measured;
  std::string input;
  ProcessModel model;      ///< fitted to the step response
  double dead_time = 0.0;  ///< model + the loop's input delay + dt/2: what the rule used
  PidGains designed;       ///< the rule's gains (ideal form)
  PidGains written;        ///< in the table: tau_i less tau_i_offset
  std::string note;        ///< clamping, derivative sign, rule failures
  LoopCheck check;
};

struct DesignedPoint {
  OperatingPoint point;
  LinearModel model;
  /// d(steady x_c)/d u_m over the controlled x manipulated pairs; NaN where the response
  /// integrates (the rate is then in `integrating_rate`).
  Eigen::MatrixXd steady_state_gain;
  Eigen::MatrixXd integrating_rate;
  /// Empty when the point was not found; at a found point whose loops could not all be tuned
  /// (`problem` says which and why), what was computed, each failed loop's reason in its note.
  std::vector<LoopDesign> loops;
  /// Empty when the point gives the table a breakpoint; else why not ("a loop could not be
  /// tuned: loop x <- u: <reason>", or the operating point's problem).
  std::string problem;
  bool usable() const { return problem.empty(); }
  /// What gave the point's gains: the rule ("simc-pi"), or "simc-pi, optimised by de".
  std::string rule;
  /// With `optimise`: the check's cost with the rule's gains and with the optimised ones.
  double rule_cost = std::numeric_limits<double>::quiet_NaN();
  double optimised_cost = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t optimise_seed = 0;  ///< the point's search seed (with `optimise`)
  /// From the check, the fit errors and the local gain (judge_points); a point that is not
  /// usable has none.
  Verdict verdict = Verdict::passed;
  std::vector<std::string> reasons;  ///< why it is not passed, one phrase each
};

struct GainScheduleDesign {
  DesignRequest request;
  OperatingPointSetup setup;
  std::vector<DesignedPoint> points;
  /// The breakpoints and table columns: the found points only.
  std::vector<double> breakpoints;
  /// Per loop, [low, high] of kp, tau_i, tau_d: the reference loop's, widened to hold the table.
  std::vector<std::array<std::array<double, 2>, 3>> bounds;
  std::string
      table_yaml;  ///< `<table_name>: {plugin: gain_table, settings: ...}`, two-space indented
  /// The usable points' verdicts counted: passed, warning, failed.
  std::array<std::size_t, 3> verdicts{};
  /// The found points' violations of the loop's constraints, one phrase each
  /// (operating_point_constraints.hpp).
  std::vector<std::string> constraint_warnings;
};

/// Thrown by design_gain_schedule when no grid point gives a usable local design: the message
/// lists each point's problem, and `design()` holds what was computed (the operating points and
/// the loops that were tried), for the files that say why.
class NoUsableDesign : public ConfigError {
 public:
  NoUsableDesign(const std::string& message, GainScheduleDesign design)
      : ConfigError(message), design_(std::make_shared<GainScheduleDesign>(std::move(design))) {}
  const GainScheduleDesign& design() const { return *design_; }

 private:
  std::shared_ptr<const GainScheduleDesign> design_;  // shared: exceptions are copied
};

/// The whole design. Throws NoUsableDesign when no grid point gives a usable local design.
GainScheduleDesign design_gain_schedule(const Experiment& experiment, const DesignRequest& request);

}  // namespace gs::design
