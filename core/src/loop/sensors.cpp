#include "gainsched/engine/loop/sensors.hpp"

#include <algorithm>
#include <limits>

namespace gs {

void SensorBank::begin(const Measurements& sensors, std::uint64_t seed, std::size_t sub_episode,
                       bool noisy) {
  sensors_ = &sensors;
  if (!sensors.declared)
    return;
  noisy_ = noisy && std::any_of(sensors.sensors.begin(), sensors.sensors.end(),
                                [](const Sensor& s) { return s.noisy(); });
  if (noisy_)
    random_.reseed(derive_seed(seed, {sub_episode, kNoiseStream}));
  const std::size_t width = sensors.sensors.size();
  const std::size_t depth = sensors.max_delay() + 1;
  if (samples_.width() != width || samples_.depth() != depth) {
    held_.assign(width, 0.0);
    samples_ = History(depth, width);
  }
}

void SensorBank::measure(std::size_t step, std::span<double> values) {
  const std::vector<Sensor>& sensors = sensors_->sensors;
  for (std::size_t j = 0; j < sensors.size(); ++j) {
    const Sensor& s = sensors[j];
    if (step % s.period != 0)
      continue;
    double value = values[s.state];
    if (noisy_ && s.noisy()) {
      value += s.noise == NoiseDistribution::uniform ? random_.uniform(-s.scale, s.scale)
                                                     : s.scale * random_.normal();
    }
    held_[j] = value;
  }
  // Before step 0 the sensors had been reading the initial sample for as long as a delay
  // reaches back.
  if (step == 0)
    samples_.fill(held_);
  else
    samples_.push(held_);
  std::fill(values.begin(), values.end(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t j = 0; j < sensors.size(); ++j)
    values[sensors[j].state] = samples_.age(sensors[j].delay)[j];
}

}  // namespace gs
