#pragma once
// Steady-state analysis of a plant: steady states (alone or over a grid of inputs), the
// steady-state gain matrix by finite differences, the relative gain array (RGA) and the pairing it
// suggests; and the experiment file's `analysis:` section that configures them.
//
// A steady state is found by simulation, not by root finding: from an initial state, with inputs
// and disturbances held, the plant is integrated interval by interval (with the experiment's
// integrator) until the scaled derivative norm
//     residual = max_i |dx_i/dt| / max(1, |x_i|)
// is at most `tolerance`. This finds the steady state the plant actually settles to from there
// (a stable one; with multiple steady states, the one whose basin holds the initial state), and a
// state with dx/dt = 0 exactly, like a tank volume when inflow equals outflow, is no obstacle.
// When the plant does not settle within `max_time` (an integrating state that keeps drifting, a
// limit cycle), leaves a state's physical range or fails to integrate, the result says so.

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gainsched/config.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"

namespace gs {

class Experiment;

struct SteadyStateOptions {
  double interval = 1.0;    ///< time integrated between two checks of the residual
  double tolerance = 1e-9;  ///< on the scaled derivative norm (per unit of time)
  double max_time = 1e4;    ///< give up after integrating this long
  IntegratorSettings integrator;
};

/// Everything held constant: one value per plant input, disturbance and parameter.
struct OperatingConditions {
  std::vector<double> inputs;
  std::vector<double> disturbances;
  std::vector<double> parameters;
};

struct SteadyState {
  std::vector<double> state;       ///< where the integration stopped
  std::vector<double> derivative;  ///< dx/dt there
  bool converged = false;
  double time = 0.0;      ///< time integrated
  double residual = 0.0;  ///< scaled derivative norm at `state`
  std::string problem;    ///< why it did not converge (empty when it did)
};

/// The scaled derivative norm of the header at x; writes dx/dt into `dxdt`.
double steady_state_residual(const Plant& plant, std::span<const double> x,
                             const OperatingConditions& conditions, std::span<double> dxdt);

/// Finds steady states of one plant; owns one integrator (not thread-safe).
class SteadyStateSolver {
 public:
  /// `plant` must outlive the solver. Throws ConfigError on unusable options.
  SteadyStateSolver(const Plant& plant, const SteadyStateOptions& options);
  ~SteadyStateSolver();
  SteadyStateSolver(const SteadyStateSolver&) = delete;
  SteadyStateSolver& operator=(const SteadyStateSolver&) = delete;

  SteadyState solve(const std::vector<double>& initial_state,
                    const OperatingConditions& conditions);
  /// The state after integrating exactly `horizon` from `initial_state` (no convergence test).
  std::vector<double> respond(const std::vector<double>& initial_state,
                              const OperatingConditions& conditions, double horizon);

  const SteadyStateOptions& options() const { return options_; }

 private:
  const Plant& plant_;
  SteadyStateOptions options_;
  std::unique_ptr<Integrator> integrator_;
};

/// One input of a sweep and its values.
struct SweepAxis {
  std::size_t input = 0;
  std::vector<double> values;
};

struct SweepPoint {
  std::vector<double> inputs;  ///< every input, the swept ones at this point's values
  SteadyState result;
};

/// Steady states over the grid of `axes` (the first axis varies slowest), the other inputs as in
/// `base`. Each point starts from `initial_state`, or, with `continuation`, from the previous
/// point's steady state (which follows one branch when there are several, and is faster).
std::vector<SweepPoint> sweep_steady_states(const Plant& plant,
                                            const std::vector<double>& initial_state,
                                            const OperatingConditions& base,
                                            const std::vector<SweepAxis>& axes,
                                            const SteadyStateOptions& options, bool continuation);

struct GainSettings {
  std::vector<std::size_t> outputs;  ///< state indices: the rows of the gain matrix
  std::vector<std::size_t> inputs;   ///< input indices: its columns
  double relative_step = 1e-3;       ///< step of input j: relative_step * |u0_j| (or * its range)
  /// Without a horizon, K_ij = d(steady y_i)/d u_j; with one, the derivative of y_i after that
  /// long from the operating point's steady state (for outputs that integrate, which have no
  /// steady-state gain).
  std::optional<double> horizon;
};

struct GainMatrix {
  Eigen::MatrixXd gain;             ///< outputs x inputs
  std::vector<double> input_steps;  ///< the finite-difference step of each input
  SteadyState operating_point;      ///< the steady state at the nominal conditions
};

/// The gain matrix by central differences around the steady state reached from `initial_state`
/// at `conditions`. Throws ConfigError when the operating point, or (without a horizon) a
/// perturbed point, has no steady state, naming the states that do not settle.
GainMatrix gain_matrix(const Plant& plant, const std::vector<double>& initial_state,
                       const OperatingConditions& conditions, const GainSettings& settings,
                       const SteadyStateOptions& options);

/// RGA = K .* inv(K)^T. Throws gs::Error when K is not square or is singular.
Eigen::MatrixXd relative_gain_array(const Eigen::MatrixXd& gain);

/// pairing[i] = the input (column) paired with output i: the permutation whose relative gains are
/// nearest 1 in total (for a 2x2: the diagonal iff lambda_11 >= 0.5).
std::vector<std::size_t> suggest_pairing(const Eigen::MatrixXd& rga);

/// `analysis.steady_state`.
struct SteadyStateAnalysis {
  std::vector<SweepAxis> sweep;      ///< one or two inputs
  std::vector<std::size_t> outputs;  ///< states to plot (all are written to the CSV)
  std::vector<double> initial_state;
  OperatingConditions conditions;  ///< the inputs not swept, disturbances, parameters
  SteadyStateOptions options;
  bool continuation = false;
};

/// `analysis.rga`.
struct RgaAnalysis {
  std::vector<double> initial_state;
  OperatingConditions conditions;  ///< u0 (every input), disturbances, parameters
  GainSettings gains;
  SteadyStateOptions options;
};

struct AnalysisSettings {
  SteadyStateAnalysis steady_state;
  RgaAnalysis rga;
};

/// Reads an `analysis:` section (`node` may be null: every default; keys in
/// core/src/analysis/analysis_settings.cpp). An experiment file's `sweep` and `rga.inputs` replace
/// its preset's rather than merging with them; `rga.horizon: null` cancels a preset's horizon.
/// Every key is validated and every name checked against the experiment's plant. Defaults: sweep
/// the first input over its bounds in 101 points; outputs the controlled variables; rga over every
/// input at its nominal value; the experiment's initial state, nominal disturbances, parameters and
/// integrator; interval = loop dt; max_time = 10000 intervals; tolerance 1e-9 (steady_state) and
/// 1e-13 (rga, whose gains divide a state's error by the input step); relative_step 1e-3.
AnalysisSettings parse_analysis(const ConfigNode& node, const Experiment& experiment);
/// parse_analysis of the experiment's `analysis:` section, or of nothing when it has none.
AnalysisSettings analysis_settings(const Experiment& experiment);

}  // namespace gs
