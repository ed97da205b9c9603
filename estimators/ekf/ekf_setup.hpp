#pragma once
// What an `ekf` estimator is built from: its settings read and checked against the plant and the
// measurements (each refusal located at the value), with every default filled in. Shared by an
// estimator and its clones.

#include <cstddef>
#include <string>
#include <vector>

#include "augmented_model.hpp"
#include "gainsched/estimator.hpp"
#include "gainsched/integrator.hpp"

namespace gs::estimators {

enum class ObservabilityCheck { refuse, warn, off };

struct EkfSetup {
  std::size_t states = 0;          ///< n, the plant's states, first in the estimate
  std::size_t inputs = 0;          ///< m, the plant's inputs
  std::vector<std::string> names;  ///< states, estimated disturbances/parameters, output biases
  std::vector<EstimatedVariable> estimated;
  /// The model's disturbances and parameters (those estimated start here).
  std::vector<double> disturbances;
  std::vector<double> parameters;
  /// Which model the filter predicts with, for its statistics: "nominal" (plant.parameters), or
  /// "parameters: <names>" when its settings override some.
  std::string model = "nominal";
  std::vector<std::size_t> measured;  ///< plant state of each measured value
  /// Index in the estimate of each measured value's output bias, or 0 when it has none (index 0
  /// is a state, never a bias).
  std::vector<std::size_t> bias;
  std::vector<double> process_std;      ///< per estimated variable, per control interval
  std::vector<double> measurement_std;  ///< per measured value
  std::vector<double> initial_std;      ///< per estimated variable
  std::vector<double> operating_state;  ///< x0 of the loop (the observability check's point)
  std::vector<double> operating_inputs;
  double dt = 1.0;
  IntegratorSettings integrator;
  ObservabilityCheck observability = ObservabilityCheck::refuse;

  std::size_t size() const { return names.size(); }
  std::size_t augmented() const { return estimated.size(); }
  /// The model value of estimated variable i (its initial estimate).
  double model_value(std::size_t i) const;
};

/// Reads `args.settings`; ConfigError naming file:line:col, key and value.
EkfSetup read_ekf_setup(const EstimatorArgs& args);

}  // namespace gs::estimators
