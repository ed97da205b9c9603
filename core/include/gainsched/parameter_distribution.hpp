#pragma once
// Plant parameters that vary (docs/uncertainty.md): a scenario or sub-episode may set a plant
// parameter to another value than the experiment's (the nominal model's) or draw it from a
// distribution for every rollout, the plant a controller is tested or trained on.

#include <cstddef>
#include <limits>
#include <string>

namespace gs {

enum class ParameterDistributionKind {
  normal,     ///< mean, std_dev, optionally truncated to [low, high]
  uniform,    ///< on [low, high]
  lognormal,  ///< exp of a normal of log-mean mu and log-std sigma (mean and std_dev of the log)
};

/// How one parameter of the simulated plant is drawn for each rollout. The relative form
/// (`relative: r` in a file) is read into a normal or uniform around the nominal value.
struct ParameterDistribution {
  std::string name;       ///< the plant parameter's name
  std::size_t index = 0;  ///< its index in Plant::parameters()
  ParameterDistributionKind kind = ParameterDistributionKind::normal;
  double mean = 0.0;     ///< normal: the mean; lognormal: the mean of log(value)
  double std_dev = 0.0;  ///< normal: the standard deviation; lognormal: that of log(value)
  /// uniform: the interval; normal: the truncation (infinite: none); lognormal: unused.
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
};

}  // namespace gs
