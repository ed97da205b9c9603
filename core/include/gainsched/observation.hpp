#pragma once
// What a controller sees at step k of an episode.

#include <cstddef>
#include <span>
#include <string>

#include "gainsched/history.hpp"

namespace gs {

struct SubEpisode;

class Observation {
 public:
  Observation(const History& measurements, const History& shown_setpoints,
              std::span<const double> setpoint, std::span<const double> previous_inputs,
              std::size_t step, double time, double dt, const SubEpisode* sub_episode = nullptr,
              std::size_t sub_episode_index = 0)
      : measurements_(measurements),
        shown_setpoints_(shown_setpoints),
        setpoint_(setpoint),
        previous_inputs_(previous_inputs),
        step_(step),
        time_(time),
        dt_(dt),
        sub_episode_(sub_episode),
        sub_episode_index_(sub_episode_index) {}

  /// The measured state vector (every plant state) `age` steps ago; 0 is the measurement taken
  /// before this step. After a reset every slot holds the initial state.
  std::span<const double> measurement(std::size_t age = 0) const { return measurements_.age(age); }
  /// The setpoints in force at this step, one per controlled variable: what errors are made of.
  std::span<const double> setpoint() const { return setpoint_; }
  /// The setpoints as a policy is shown them, `age` steps back. Equal to setpoint() history unless
  /// the loop declares a setpoint lag (the reference implementation shows them one step late).
  std::span<const double> shown_setpoint(std::size_t age = 0) const {
    return shown_setpoints_.age(age);
  }
  /// The inputs applied at the previous step (after clamping and warm-up).
  std::span<const double> previous_inputs() const { return previous_inputs_; }
  std::size_t history_depth() const { return measurements_.depth(); }
  std::size_t step() const { return step_; }
  double time() const { return time_; }
  double dt() const { return dt_; }
  /// The sub-episode being run (its whole setpoint and disturbance schedules), null outside a
  /// closed loop. Reading its future is a choice a controller must declare: nmpc does with
  /// `preview: true`, and open_loop uses the index to find its inputs.
  const SubEpisode* sub_episode() const { return sub_episode_; }
  std::size_t sub_episode_index() const { return sub_episode_index_; }

  /// The estimate of the controller's estimator (the controller section's `estimator:`,
  /// docs/estimation.md) after its update with this step's measurement: the plant's states in
  /// plant order, then the augmented variables, named by estimate_names(). Empty without one:
  /// a controller then reads measurement().
  std::span<const double> estimate() const { return estimate_; }
  /// Estimator::variable_names() of estimate(), in its order (empty without an estimator).
  std::span<const std::string> estimate_names() const { return estimate_names_; }
  bool has_estimate() const { return !estimate_.empty(); }
  /// Attaches an estimate (the closed loop's estimator, run before the controller).
  void set_estimate(std::span<const double> values, std::span<const std::string> names) {
    estimate_ = values;
    estimate_names_ = names;
  }

 private:
  const History& measurements_;
  const History& shown_setpoints_;
  std::span<const double> setpoint_;
  std::span<const double> previous_inputs_;
  std::size_t step_;
  double time_;
  double dt_;
  const SubEpisode* sub_episode_;
  std::size_t sub_episode_index_;
  std::span<const double> estimate_;
  std::span<const std::string> estimate_names_;
};

}  // namespace gs
