#include "gainsched/estimator.hpp"

#include <cmath>

#include "gainsched/loop_settings.hpp"
#include "gainsched/plant.hpp"

namespace gs {

MeasurementModel measure_every_state(const Plant& plant, const NoiseModel& noise) {
  MeasurementModel model;
  for (std::size_t i = 0; i < plant.state_count(); ++i) {
    model.states.push_back(i);
    const double scale = i < noise.scale.size() ? noise.scale[i] : 0.0;
    switch (noise.distribution) {
      case NoiseDistribution::none:
        model.noise_std.push_back(0.0);
        break;
      case NoiseDistribution::gaussian:
        model.noise_std.push_back(scale);
        break;
      case NoiseDistribution::uniform:
        model.noise_std.push_back(scale / std::sqrt(3.0));
        break;
    }
  }
  return model;
}

Estimator::~Estimator() = default;

nlohmann::json Estimator::statistics() const {
  return nlohmann::json::object();
}

}  // namespace gs
