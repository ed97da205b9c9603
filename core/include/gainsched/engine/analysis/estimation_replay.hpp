#pragma once
// An estimator run on a recorded closed loop (`gainsched analyze estimate`, Python's
// gainsched.estimate): the trajectory.csv of `simulate` (or any file with its columns) replayed
// through an estimator plugin, interval by interval, as the loop would run it.
//
// Row k of a trajectory holds u_k and the state after the step, x_{k+1}. The replay, per
// sub-episode: reset(prior), update(y_0) with y_0 measured from the sub-episode's initial state,
// then for each row k: predict(t_k, u_k) (u_{k-delay} under a loop.input_delay), update(y_{k+1})
// with y_{k+1} measured from row k's state (its `<state>_measured` column when the file has one,
// else the true state plus seeded gaussian sensor noise of the measurement model's standard
// deviation). Row k's `<name>_hat` column is the estimate after that update: the estimate of the
// state the row records, and of the disturbance d_k the row records. The summary compares each
// against its true value (states and disturbances from the file, parameters from the experiment;
// output biases have none).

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
  Trajectory trajectory;   ///< the recorded columns and a `<name>_hat` column per variable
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
