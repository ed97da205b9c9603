#pragma once
// An estimator run on a recorded closed loop (`gainsched analyze estimate`, Python's
// gainsched.estimate): the trajectory.csv of `simulate` (or any file with its columns) replayed
// through an estimator plugin, interval by interval, as the loop would run it.
//
// Row k of a trajectory holds the step's inputs u_k and the state after it, x_{k+1}. The replay
// runs the estimator as the loop does, before the controller of each step: per sub-episode
// reset(x_0) (the sub-episode's initial state), then at each row's step k predict() over the
// previous interval (not at k = 0) with the inputs the plant integrated there (u_{k-1}, or
// u_{k-1-delay} under a loop.input_delay), and update(y_k), y_k being the row's `<state>_meas`
// column where it has a number (the loop's sensors) and otherwise the true x_k plus seeded
// gaussian sensor noise of the measurement model's standard deviation. Row k's `<name>_hat`
// column is the estimate after that update, the one a controller would be given at step k (as
// `<state>_meas` is the measurement it was given). The summary compares each estimate with its
// true value at the step: x_k (the sub-episode's initial state, then the previous row's state),
// the row's disturbance d_k, a parameter's value; an output bias has none. A trajectory
// recorded with an estimator in the loop has that estimator's `<name>_hat` columns: the
// replay's take their place, where the first of them was (the summary's `replaced_columns`
// names them), so the loop's own estimator replayed gives the recorded columns back.

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "gainsched/config.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/estimator.hpp"

namespace gs {

class Experiment;

struct EstimationRequest {
  std::string estimator = "ekf";                                        ///< a plugin name or path
  ConfigNode settings = ConfigNode::parse("{}", "estimator settings");  ///< its settings
  MeasurementModel measurements;                                        ///< what is measured
  std::uint64_t seed = 1;  ///< the sensor noise's and the estimator's seed
  std::string scenario;    ///< the scenario recorded (its sub-episodes' initial states)
};

struct EstimationReplay {
  Trajectory trajectory;   ///< the recorded columns, with a `<name>_hat` column per variable
  nlohmann::json summary;  ///< {"estimator", "variables": {name: {"rmse", "max_error"}}, ...}
};

/// The recorded trajectory.csv `file` as a Trajectory: ConfigError naming the file and line for
/// a field that is not a number or a row of the wrong length.
Trajectory read_trajectory_csv(const std::filesystem::path& file);

/// The measurement model named by `names` (plant states) with the standard deviations `stds`
/// (one each, or empty: the loop's noise for each): ConfigError naming the unknown state.
MeasurementModel measurement_model(const Experiment& experiment,
                                   const std::vector<std::string>& names,
                                   const std::vector<double>& stds);

/// Runs the estimator over `recorded` (see above).
EstimationReplay replay_estimator(const Experiment& experiment, const Trajectory& recorded,
                                  const EstimationRequest& request);

}  // namespace gs
