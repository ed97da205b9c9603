#pragma once
// What the loop measures: one sensor per measured plant state, with its own noise, dead time and
// sampling period (the `measurements:` section, docs/estimation.md). A controller is given the
// sensors' values, never the state.
//
// Sensor j of state i, at control step k of a sub-episode (x the state the loop's `noise:` model
// leaves to the controller, n the sensor's own noise):
//   z_k = x_i,m + n_m, with m = P floor(k / P)   sampled every P steps, the last sample held;
//   y_k = z_max(0, k - D)                        then delayed by D steps (before step 0: z_0).
// Without a `measurements:` section every state is measured, noise-free, undelayed, every step:
// y_k = x_k, what the loop did before sensors existed.

#include <cstddef>
#include <string>
#include <vector>

#include "gainsched/noise_distribution.hpp"

namespace gs {

struct Sensor {
  std::string name;       ///< the measured state's name
  std::size_t state = 0;  ///< its plant state index
  /// The sensor's own noise: gaussian (scale the standard deviation) or uniform (on
  /// [-scale, scale]); none when scale is 0.
  NoiseDistribution noise = NoiseDistribution::none;
  double scale = 0.0;
  std::size_t delay = 0;   ///< D: dead time, in control steps
  std::size_t period = 1;  ///< P: sampling period, in control steps (>= 1)
  bool noisy() const { return noise != NoiseDistribution::none && scale > 0.0; }
  bool ideal() const { return !noisy() && delay == 0 && period == 1; }
};

struct Measurements {
  /// False without a `measurements:` section: every state measured ideally (sensors empty).
  bool declared = false;
  /// The sensors, in the plant's state order; a state has at most one.
  std::vector<Sensor> sensors;

  /// Whether state `state` is measured (always, when no section is declared).
  bool measures(std::size_t state) const {
    if (!declared)
      return true;
    for (const Sensor& s : sensors) {
      if (s.state == state)
        return true;
    }
    return false;
  }
  /// The largest sensor delay (0 when none is declared).
  std::size_t max_delay() const {
    std::size_t d = 0;
    for (const Sensor& s : sensors)
      d = s.delay > d ? s.delay : d;
    return d;
  }
};

}  // namespace gs
