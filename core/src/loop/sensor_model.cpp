#include "gainsched/engine/loop/sensor_model.hpp"

#include <cmath>

namespace gs {

namespace {

double standard_deviation(NoiseDistribution distribution, double scale) {
  switch (distribution) {
    case NoiseDistribution::gaussian:
      return scale;
    case NoiseDistribution::uniform:
      return scale / std::sqrt(3.0);
    case NoiseDistribution::none:
      break;
  }
  return 0.0;
}

}  // namespace

MeasurementModel sensor_model(const Plant& plant, const LoopSettings& loop,
                              const Measurements& sensors) {
  if (!sensors.declared)
    return measure_every_state(plant, loop.noise);
  MeasurementModel model;
  const NoiseModel& noise = loop.noise;
  for (const Sensor& sensor : sensors.sensors) {
    const double own = standard_deviation(sensor.noise, sensor.scale);
    const double loop_scale =
        !noise.enters_state && sensor.state < noise.scale.size() ? noise.scale[sensor.state] : 0.0;
    const double shared = standard_deviation(noise.distribution, loop_scale);
    model.states.push_back(sensor.state);
    model.noise_std.push_back(std::sqrt(own * own + shared * shared));
  }
  return model;
}

}  // namespace gs
