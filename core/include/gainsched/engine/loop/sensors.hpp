#pragma once
// The sensors of a closed loop (gainsched/measurement.hpp): what turns the state into what a
// controller is given, with each sensor's noise, sample-and-hold and dead time. One per
// ClosedLoop; buffers are sized when the sensors in force change shape, never per step.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gainsched/history.hpp"
#include "gainsched/measurement.hpp"
#include "gainsched/random.hpp"

namespace gs {

class SensorBank {
 public:
  /// The stream coordinate of the sensors' noise: sub-episode i draws it from
  /// derive_seed(seed, {i, kNoiseStream}), apart from the loop noise's derive_seed(seed, {i}),
  /// which therefore draws what it drew before sensors existed.
  static constexpr std::uint64_t kNoiseStream = 0x73656e736f72ULL;  // "sensor"

  /// Starts a sub-episode with `sensors` (which must outlive it): step 0 is next. Draws noise
  /// only when `noisy`.
  void begin(const Measurements& sensors, std::uint64_t seed, std::size_t sub_episode, bool noisy);
  /// Whether measure() changes anything (a `measurements:` section is in force).
  bool active() const { return sensors_ != nullptr && sensors_->declared; }
  /// Step `step`'s measurement: `values` holds the state (as the loop's noise model leaves it,
  /// one per plant state) on entry and the sensors' values on return, NaN at a state not
  /// measured. Steps come in order from 0. Never allocates.
  void measure(std::size_t step, std::span<double> values);

 private:
  const Measurements* sensors_ = nullptr;
  bool noisy_ = false;
  Random random_{0};
  std::vector<double> held_;  // per sensor, the last sample
  History samples_;           // the held samples of the last max_delay + 1 steps
};

}  // namespace gs
