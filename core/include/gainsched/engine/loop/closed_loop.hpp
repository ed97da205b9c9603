#pragma once
// The closed loop: a plant, an integrator and a controller run through a scenario.
//
// Per step k of a sub-episode (states x, measurement y, setpoints r, inputs u):
//   y_k = x_k (+ noise unless it enters the state), then through the sensors in force
//   (SubEpisode::measurements: noise, sample-and-hold, delay; NaN at an unmeasured state);
//   the controller sees y_k.. y_{k-depth+1},
//   r_k, the shown setpoints (r_{k-lag}...) and u_{k-1};
//   u_k = warm-up inputs for k < warmup_steps, else the controller's, clamped to the input bounds;
//   cost_k = sum_j w_j (r_j,k - x_j,k)^2 + sum_i q_i (u_i,k - u_i,k-1)^2;
//   x_{k+1} = x_k integrated over dt with u_k and d_k held (+ noise when it enters the state);
//   with loop.input_delay, the plant is given u_i,k-N_i instead of u_i,k;
//   an input with a max_rate constraint moves at most max_rate from u_{k-1} (after the bounds
//   clamp); the request beyond it is the rate violation (docs/constraints.md).
// Every rollout measures the scenario's constraints (Scenario::constraints) as it goes: states
// x_k, inputs as applied, outputs (controller signals) after compute(), each at the time since
// the scenario began.
// With an estimator (set_estimator, the controller section's `estimator:`), after the sensors of
// step k: predict() over [t_k-1, t_k] with the inputs the plant was given there (not at k = 0),
// update() with y_k (MeasurementModel order); the observation carries the estimate
// (Observation::estimate()) and its measurement() holds the estimated states instead of y_k, so
// every controller reads the filtered state. Per sub-episode i the estimator is reset from the
// sub-episode's initial state with derive_seed(seed, {i, kEstimatorStream}).
// A ClosedLoop owns its integrator, controller and estimator copies; use one per thread.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gainsched/crash_report.hpp"
#include "gainsched/engine/loop/constraints.hpp"
#include "gainsched/engine/loop/estimation_errors.hpp"
#include "gainsched/engine/loop/sensors.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/estimator.hpp"
#include "gainsched/history.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/loop_settings.hpp"
#include "gainsched/observation.hpp"
#include "gainsched/plugin_loader.hpp"
#include "gainsched/random.hpp"
#include "gainsched/scenario.hpp"

namespace gs {

struct EpisodeResult {
  double total_cost = 0.0;
  std::vector<double> sub_episode_costs;
  /// One per Scenario::constraints entry, over all its sub-episodes.
  std::vector<ViolationSummary> violations;
  /// The values drawn for Scenario::sampled_parameters in this rollout, in its order.
  std::vector<double> drawn_parameters;
  /// With an estimator: its errors over the episode, one per Estimator::variable_names() entry
  /// (ClosedLoop::estimation_errors()); empty without one.
  EstimationErrors estimation;
};

class ClosedLoop {
 public:
  /// The most steps of history a controller may ask for (Controller::history_depth()).
  static constexpr std::size_t kMaxHistoryDepth = 1'000'000;

  /// `plant` and `loop` must outlive the ClosedLoop.
  ClosedLoop(const Plant& plant, const LoopSettings& loop, const IntegratorSettings& integrator,
             PluginPtr<Controller> controller);

  /// Runs every sub-episode of `scenario` from a reset. Noise (if `with_noise` and the loop has
  /// any) of sub-episode i is drawn from a stream derived from (seed, i) alone.
  /// Appends one row per step to `record` when given (see trajectory_columns()).
  EpisodeResult run(const Scenario& scenario, std::uint64_t seed, bool with_noise,
                    Trajectory* record = nullptr);

  /// The stream coordinate of the estimator's seed: sub-episode i resets it with
  /// derive_seed(seed, {i, kEstimatorStream}).
  static constexpr std::uint64_t kEstimatorStream = 0x657374696d61746fULL;  // "estimato"

  /// Runs `estimator` (empty: none) before the controller at every step, with `measurements`
  /// what it was built on (which of y_k it is given, in its order). Call before
  /// trajectory_columns() and the first run: it adds the `<name>_hat` columns.
  void set_estimator(PluginPtr<Estimator> estimator, const MeasurementModel& measurements);
  const Estimator* estimator() const { return estimator_ ? &*estimator_ : nullptr; }
  const PluginPtr<Estimator>& estimator_plugin() const { return estimator_; }
  /// The estimation errors of the episode run last (run(), or the steps since the last
  /// begin_sub_episode() of sub-episode 0): a state's estimate against the state x_k, a
  /// disturbance's against its schedule d_k, a parameter's against the plant's value; an output
  /// bias has no truth and is not compared.
  const EstimationErrors& estimation_errors() const { return estimation_errors_; }

  /// Called before every step of run() and total_cost(), outside the plugin calls, so that what
  /// it throws ends the run as itself: how a caller stops a long run (the Python module checks
  /// for Ctrl-C). Empty (the default): nothing is called.
  void set_interruption_check(std::function<void()> check) {
    interruption_check_ = std::move(check);
  }

  /// The total cost of run(), without recording or allocating: what training evaluates.
  double total_cost(const Scenario& scenario, std::uint64_t seed, bool with_noise);

  /// sub_episode, step, time, setpoints (<name>_sp), inputs, states after the step,
  /// disturbances, the controller's signals, cost.
  std::vector<std::string> trajectory_columns() const;
  /// The same, then a signed margin per constraint of `scenario`: `margin_<name>` for its level
  /// limits and `rate_margin_<name>` for its max_rate (Constraint::margin, rate_margin; +inf in
  /// a sub-episode that does not limit it). A record with these columns gets the margins.
  /// Then, when some sub-episode of `scenario` declares `measurements:`, `<state>_meas` for each
  /// state one of them measures (plant order): the measurement the controller was given at the
  /// row's step (NaN in a sub-episode that does not measure it), before an estimator's estimate
  /// replaces it. Then, with an estimator, `<name>_hat` per estimated variable: the estimate
  /// after the update of the row's step.
  std::vector<std::string> trajectory_columns(const Scenario& scenario) const;

  /// The violations of the scenario run last (run(), total_cost(), or the sub-episodes stepped
  /// so far), one per Scenario::constraints entry.
  const std::vector<ViolationSummary>& violations() const { return monitor_.summaries(); }
  /// The limits in force in the sub-episode under way, one per Scenario::constraints entry.
  const std::vector<Constraint>& constraints_in_force() const { return monitor_.constraints(); }
  /// After act(): the signed margins of the step just taken, one per margin column of
  /// trajectory_columns(scenario), the values its row records (the state the step led to, the
  /// input applied, the move requested). `margins` has room for them; returns how many it
  /// wrote. Never allocates.
  std::size_t step_margins(std::span<double> margins) const;

  /// Step by step, what run() does for one sub-episode (an environment's reset and step):
  /// begin_sub_episode() resets the loop, then for each of the sub-episode's steps observe()
  /// prepares step k's observation and act() lets the controller choose u_k, integrates over dt
  /// and returns cost_k (appending a row to `record` when given, as run() does).
  void begin_sub_episode(const Scenario& scenario, std::size_t index, std::uint64_t seed,
                         bool with_noise, Trajectory* record = nullptr);
  Observation observe();
  double act(const Observation& observation, Trajectory* record = nullptr);
  /// The step observe() prepares next; the sub-episode is over when it reaches its steps.
  std::size_t step() const { return step_; }
  /// The plant state x_k (after the last act()), its last inputs u_{k-1} and the disturbances.
  std::span<const double> state() const { return state_; }
  std::span<const double> previous_inputs() const { return previous_inputs_; }
  std::span<const double> disturbances() const { return disturbances_; }
  std::span<const double> setpoint() const { return setpoint_; }

  Controller& controller() { return *controller_; }
  const PluginPtr<Controller>& controller_plugin() const { return controller_; }

 private:
  double run_sub_episode(const Scenario& scenario, std::size_t index, std::uint64_t seed,
                         bool with_noise, Trajectory* record);
  void record_row(double cost, Trajectory& record);
  void add_noise(std::span<double> values);
  void check_state_ranges(double time) const;
  /// Sizes the monitor and its buffers for `scenario` (once per scenario, not per step).
  void prepare_constraints(const Scenario& scenario);
  /// The states of `scenario`'s `<state>_meas` columns (once per scenario, not per step).
  void prepare_measured_columns(const Scenario& scenario);
  /// With an estimator: predict, update with y_k, compare with the truth, show the estimate.
  void estimate(std::size_t step);
  /// Step k's values and moves to the monitor; `requested` the inputs after the bounds clamp.
  void observe_constraints();
  /// "scenario '<name>', sub-episode <i>, step <k>", for messages.
  static std::string describe(const EpisodePosition& position);

  const Plant& plant_;
  const LoopSettings& loop_;
  std::function<void()> interruption_check_;
  std::unique_ptr<Integrator> integrator_;
  PluginPtr<Controller> controller_;
  std::shared_ptr<const PluginSite> plant_site_;
  // The plant call a step makes, named once for the crash report.
  const char* plant_step_call_;
  // Where the episode is, for messages and the crash report (crash_report.hpp).
  EpisodePosition position_;
  Random random_;
  // The sub-episode under way (begin_sub_episode()).
  const Scenario* scenario_ = nullptr;
  const SubEpisode* sub_ = nullptr;
  std::size_t sub_index_ = 0;
  std::size_t step_ = 0;
  double time_ = 0.0;
  bool noise_on_measurement_ = false;
  bool noise_enters_state_ = false;
  std::size_t signal_count_ = 0;
  // Work buffers, sized once.
  std::vector<double> state_;
  std::vector<double> measurement_;
  std::vector<double> previous_measurement_;
  std::vector<double> setpoint_;
  std::vector<double> inputs_;
  std::vector<double> previous_inputs_;
  std::vector<double> disturbances_;
  std::vector<double> row_;
  History measurements_;
  History shown_setpoints_;
  // Dead time (LoopSettings::input_delay): the commanded inputs of the last max_input_delay_
  // steps, and the delayed inputs the plant is given. Sized once; unused without a delay.
  std::size_t max_input_delay_ = 0;
  History past_inputs_;
  std::vector<double> delayed_inputs_;
  // Constraints (prepare_constraints): the monitor of the scenario under way, what it is given
  // per step, the signal each output constraint reads (npos: this controller has none), the
  // inputs with a max_rate, and the time the earlier sub-episodes of the scenario took.
  ConstraintMonitor monitor_;
  const Scenario* monitored_ = nullptr;
  std::vector<double> constraint_values_;
  std::vector<double> constraint_moves_;
  std::vector<std::size_t> constraint_signals_;
  std::vector<double> requested_inputs_;
  std::vector<double> rate_limits_;  // per input; +inf without a max_rate
  bool rate_limited_ = false;
  bool reads_signals_ = false;
  bool record_margins_ = false;
  // Sensors (SensorBank) and the states of the scenario's `<state>_meas` columns.
  SensorBank sensors_;
  const Scenario* measured_for_ = nullptr;
  std::vector<std::size_t> measured_columns_;
  bool record_measured_ = false;
  double elapsed_before_sub_ = 0.0;
  // The estimator (set_estimator), what it is given (the measured states, in its order, and
  // their values y_k), the measurement before the estimate replaced it (for `_meas`), the
  // start of the interval last integrated, the truth of each estimated variable and the errors.
  enum class Truth { state, disturbance, parameter, none };
  PluginPtr<Estimator> estimator_;
  std::vector<std::size_t> estimated_from_;
  std::vector<double> estimator_input_;
  std::vector<double> raw_measurement_;
  double interval_start_ = 0.0;
  std::vector<Truth> truth_kinds_;
  std::vector<std::size_t> truth_indices_;
  EstimationErrors estimation_errors_;
  bool record_estimate_ = false;
};

}  // namespace gs
