#pragma once
// An estimator turns what the sensors report into an estimate of the plant's state and of the
// disturbances and parameters it is asked to track (augmented states), for a model-based
// controller that needs the whole state.
//
// The loop runs one estimator per episode worker (made with clone()), once per control interval
// before the controller: at step k, predict() over the previous interval with the inputs applied
// in it (not at k = 0), then update() with the measurement of step k; the controller then reads
// estimate(). Everything an estimator does is a function of its settings, the seed given to
// reset() and the calls since, so an estimate is the same on any thread and any number of them.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/controller.hpp"

namespace gs {

class ConfigNode;
class Plant;
struct LoopSettings;
struct IntegratorSettings;
struct NoiseModel;

/// What is measured: y_i = x[states[i]] plus sensor noise of standard deviation noise_std[i].
struct MeasurementModel {
  std::vector<std::size_t> states;  ///< the plant state index of each measured value, in y order
  std::vector<double> noise_std;    ///< one per measured value; 0 for a noise-free sensor
  std::size_t size() const { return states.size(); }
};

/// Every state measured, with the standard deviation of `noise` (a uniform band of half-width
/// a has a = sqrt(3) std): what a loop without a `measurements:` section measures.
MeasurementModel measure_every_state(const Plant& plant, const NoiseModel& noise);

/// What an estimator plugin's constructor receives.
struct EstimatorArgs {
  const ConfigNode& settings;  ///< the estimator's `settings:` section (may be empty)
  const Plant& plant;
  const ControlLoop& loop;  ///< dt and the controlled variables
  const MeasurementModel& measurements;
  /// The loop's parameters, initial state and inputs and noise (the operating point an
  /// estimator linearises at, the defaults of its covariances). Null outside an experiment.
  const LoopSettings* loop_settings = nullptr;
  const IntegratorSettings* integrator = nullptr;  ///< null: the estimator's own choice
};

class Estimator {
 public:
  virtual ~Estimator();

  virtual std::unique_ptr<Estimator> clone() const = 0;

  /// The names of the estimated variables, in estimate() order: the plant's states, then the
  /// augmented ones (a disturbance's or parameter's own name, "<state>_bias" for an output
  /// disturbance on a measured state).
  virtual const std::vector<std::string>& variable_names() const = 0;
  std::size_t size() const { return variable_names().size(); }

  /// Starts an episode from the prior state x0 (before the first measurement); augmented
  /// variables start at their model values. `seed` seeds whatever the estimator draws.
  virtual void reset(std::span<const double> x0, std::uint64_t seed) = 0;
  /// Propagates the estimate over the control interval [t, t + dt] in which `inputs` were held.
  /// Must not allocate.
  virtual void predict(double t, std::span<const double> inputs) = 0;
  /// Corrects the estimate with one measurement (MeasurementModel order). Must not allocate.
  virtual void update(std::span<const double> measured) = 0;

  /// The estimate, one value per variable_names() entry.
  virtual std::span<const double> estimate() const = 0;
  /// Its covariance, size() x size(), column-major.
  virtual std::span<const double> covariance() const = 0;

  /// Counts and notes since it was made or cloned (for summaries); the default is {}.
  virtual nlohmann::json statistics() const;

 protected:
  Estimator() = default;
  Estimator(const Estimator&) = default;
  Estimator& operator=(const Estimator&) = default;
};

}  // namespace gs
