#pragma once
// An experiment's closed loop one step at a time, with the controller's choice made outside:
// what a reinforcement-learning environment (the Python package's gainsched.Env) is built on.
//
// The agent's interface comes from the experiment:
//   observation: the `observation:` settings of controller `like` (cirl, mlp) when it has them,
//       the normalised features its network reads; otherwise every measured state (every state
//       without `loop.measurements:`; only the loop's sensors with it: the agent sees what a
//       controller sees, noise, sampling and delay included), then every setpoint, in their
//       units.
//   action, ActionMode::inputs: the plant inputs in their units, within their bounds (pure RL).
//   action, ActionMode::pid_gains: a in [-1, 1] per gain (kp, tau_i, tau_d) of each of the
//       `loops:` of controller `like`, mapped onto their bounds and through its PID layer, as
//       the cirl controller maps its network's output (control-informed RL).
// An episode is a scenario: its sub-episodes one after the other, each from its reset, with the
// noise of ClosedLoop::run(scenario, seed): the same seed gives the same episode as a run.
// After the last step the observation is that of the final state, built as for a step beyond
// the scenario (what Gymnasium returns with terminated): its measurements (with their noise),
// the setpoints in force at the last step (a schedule holds its last value) and the last
// inputs. Building it changes nothing a run computes: costs and trajectory stay a run's.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gainsched/controller.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/observation_features.hpp"
#include "gainsched/pid_law.hpp"

namespace gs {

class Experiment;

enum class ActionMode { inputs, pid_gains };

/// "inputs" or "pid_gains"; ConfigError naming both otherwise.
ActionMode parse_action_mode(const std::string& text);

/// The agent's side of the loop: its observation and its action space.
class AgentInterface {
 public:
  /// `like` is a controller of `experiment` ("" for none, allowed with ActionMode::inputs only).
  AgentInterface(const Experiment& experiment, ActionMode mode, const std::string& like);

  ActionMode mode() const { return mode_; }
  const std::vector<std::string>& observation_names() const { return observation_names_; }
  std::size_t observation_size() const { return observation_names_.size(); }
  const std::vector<std::string>& action_names() const { return action_names_; }
  std::size_t action_size() const { return action_names_.size(); }
  const std::vector<double>& action_lower() const { return action_lower_; }
  const std::vector<double>& action_upper() const { return action_upper_; }
  std::size_t history_depth() const;

  /// Writes observation_size() values; never allocates.
  void observe(const Observation& observation, std::span<double> values) const;
  /// The plant states the observation (and a PID layer's errors) read.
  const std::vector<std::size_t>& observed_states() const { return observed_states_; }
  /// Throws std::invalid_argument unless `action` has action_size() finite values.
  void check_action(std::span<const double> action) const;

 private:
  friend class AgentController;
  ActionMode mode_;
  std::optional<ObservationFeatures> features_;
  std::vector<std::string> observation_names_;
  std::vector<std::size_t> measured_states_;  // without features: the states shown, in order
  std::vector<std::size_t> observed_states_;
  std::vector<std::string> action_names_;
  std::vector<double> action_lower_;
  std::vector<double> action_upper_;
  std::vector<PidLoop> pid_loops_;
  PidOptions pid_options_;
  std::vector<double> input_lower_;
  std::vector<double> input_upper_;
};

/// A controller whose action is chosen outside the engine: either set before each step
/// (set_action(), what EpisodeStepper does) or asked of `policy` from the observation at each
/// compute() (a Python callable plugged into a closed loop). Signals: with PID gains, the gains
/// used then the actions a0, a1, ... (as cirl records them); with inputs, none.
class AgentController final : public Controller {
 public:
  /// Writes the action for the observation's values.
  using Policy = std::function<void(std::span<const double> observation, std::span<double> action)>;

  explicit AgentController(std::shared_ptr<const AgentInterface> agent, Policy policy = {});

  /// The action of the next compute(); `action` must outlive it.
  void set_action(std::span<const double> action) { action_ = action; }

  std::unique_ptr<Controller> clone() const override;
  std::size_t history_depth() const override { return agent_->history_depth(); }
  std::optional<std::vector<std::size_t>> observed_states() const override {
    return agent_->observed_states();
  }
  void reset() override;
  void compute(const Observation& observation, std::span<double> inputs) override;
  std::vector<std::string> signal_names() const override { return signal_names_; }
  std::span<const double> signals() const override { return signals_; }
  ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double> values) override;

 private:
  std::shared_ptr<const AgentInterface> agent_;
  Policy policy_;
  PidLayer layer_;
  std::vector<double> gain_lower_;
  std::vector<double> gain_upper_;
  std::vector<PidGains> gains_;
  std::vector<std::string> signal_names_;
  std::vector<double> signals_;
  std::vector<double> observation_buffer_;
  std::vector<double> action_buffer_;
  std::span<const double> action_;
};

/// One scenario of an experiment, stepped by reset() and step(). Not thread-safe; the
/// experiment must outlive it.
class EpisodeStepper {
 public:
  EpisodeStepper(const Experiment& experiment, std::shared_ptr<const AgentInterface> agent,
                 const std::string& scenario, bool noise, bool record = false);

  const AgentInterface& agent() const { return *agent_; }
  const Scenario& scenario() const { return scenario_; }
  bool noise() const { return noise_; }

  /// Starts an episode whose noise is that of ClosedLoop::run(scenario, seed, noise).
  void reset(std::uint64_t seed);
  /// The observation the next step's action answers; after the last step, that of the final
  /// state, which no action answers.
  std::span<const double> observation() const { return observation_; }

  struct StepResult {
    double cost = 0.0;        ///< the step's cost (the reward is its negative)
    bool terminated = false;  ///< the scenario's last step was taken: reset() before stepping on
  };
  /// Applies `action` for one control interval; std::invalid_argument for a bad action,
  /// std::logic_error before reset() or after the end.
  StepResult step(std::span<const double> action);

  std::size_t sub_episode() const { return sub_episode_; }
  /// The step within the sub-episode, and the episode's steps so far.
  std::size_t step_in_sub_episode() const { return loop_.step(); }
  std::size_t steps_taken() const { return steps_taken_; }
  std::span<const double> state() const { return loop_.state(); }
  std::span<const double> last_inputs() const { return loop_.previous_inputs(); }
  /// The simulated plant's parameters in the sub-episode under way (ClosedLoop::plant_parameters:
  /// the scenario's values, with the draws reset() made for this episode written over them).
  std::span<const double> plant_parameters() const { return loop_.plant_parameters(); }
  /// The episode so far (with `record`), with ClosedLoop::trajectory_columns().
  const Trajectory& trajectory() const { return trajectory_; }

  // The scenario's constraints step by step (docs/constraints.md): per margin column of
  // ClosedLoop::trajectory_columns(scenario) ("margin_T", "rate_margin_u"), the last step's
  // signed margin (the value its trajectory row records: the state the step led to, the input
  // applied, the move requested; +inf before the first step and where a sub-episode sets no
  // such limit) and whether the limit in force then was hard.
  const std::vector<std::string>& margin_names() const { return margin_names_; }
  std::span<const double> margins() const { return margins_; }
  bool margin_hard(std::size_t column) const { return margin_hard_[column] != 0; }
  /// The episode's violation metrics so far, one per Scenario::constraints entry (the loop's:
  /// step k charged for x_k, as its cost).
  const std::vector<ViolationSummary>& violations() const { return loop_.violations(); }

 private:
  void observe();

  std::shared_ptr<const AgentInterface> agent_;
  const Scenario& scenario_;
  bool noise_;
  bool record_;
  AgentController* controller_;  // owned by loop_
  ClosedLoop loop_;
  std::optional<Observation> current_;
  std::vector<double> observation_;
  std::uint64_t seed_ = 0;
  std::size_t sub_episode_ = 0;
  std::size_t steps_taken_ = 0;
  bool running_ = false;
  Trajectory trajectory_;
  std::vector<std::string> margin_names_;
  std::vector<double> margins_;
  std::vector<char> margin_hard_;
};

}  // namespace gs
