// `loop.measurements`: the sensors (docs/estimation.md), the overrides a scenario or sub-episode
// writes over them, and the check that every controller is given what it reads.
//
// In `loop:` beside `noise:`, because the loop is what samples them: `noise:` stays the paper's
// model of the state the controller is shown, and a sensor measures that value (its own noise
// added, sampled, delayed). A scenario or sub-episode writes its own `measurements:` over the
// loop's, variable by variable (`T: null` takes a sensor away).

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "experiment_sections.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs::detail {

namespace {

// A sensor's dead time is a ring buffer of that many steps per loop: refuse sizes that are typos.
constexpr std::size_t kMaxSensorSteps = 100000;

double read_noise_scale(const ConfigNode& node) {
  const double value = node.as_double();
  if (!std::isfinite(value) || value < 0.0)
    node.fail(fmt::format("expected a finite, non-negative number, found {}", value));
  return value;
}

// The sampling period, a time, as a whole number of control steps.
std::size_t read_period(const ConfigNode& node, double dt) {
  const double period = node.as_double();
  if (!std::isfinite(period) || period <= 0.0)
    node.fail(fmt::format("expected a positive sampling period, found {}", period));
  const double steps = std::round(period / dt);
  if (steps < 1.0 || std::abs(steps * dt - period) > 1e-9 * period) {
    node.fail(fmt::format("a sampling period of {} is not a multiple of the time step dt = {}",
                          period, dt));
  }
  if (steps > static_cast<double>(kMaxSensorSteps)) {
    node.fail(
        fmt::format("a sampling period of {} is more than {} time steps", period, kMaxSensorSteps));
  }
  return static_cast<std::size_t>(steps);
}

Sensor read_sensor(const std::string& name, std::size_t state, const ConfigNode& entry, double dt) {
  Sensor sensor;
  sensor.name = name;
  sensor.state = state;
  entry.allow_only({"std_dev", "band", "delay", "period"});
  const auto std_dev = entry.find("std_dev");
  const auto band = entry.find("band");
  if (std_dev && !std_dev->is_null() && band && !band->is_null()) {
    band->fail(
        "a sensor's noise is either gaussian (std_dev) or uniform (band), not both: remove one");
  }
  if (std_dev && !std_dev->is_null()) {
    sensor.noise = NoiseDistribution::gaussian;
    sensor.scale = read_noise_scale(*std_dev);
  } else if (band && !band->is_null()) {
    sensor.noise = NoiseDistribution::uniform;
    sensor.scale = read_noise_scale(*band);
  }
  if (sensor.scale == 0.0)
    sensor.noise = NoiseDistribution::none;
  if (const auto delay = entry.find("delay"); delay && !delay->is_null()) {
    sensor.delay = delay->as_size();
    if (sensor.delay > kMaxSensorSteps) {
      delay->fail(fmt::format("expected a delay of at most {} steps, found {}", kMaxSensorSteps,
                              sensor.delay));
    }
  }
  if (const auto period = entry.find("period"); period && !period->is_null())
    sensor.period = read_period(*period, dt);
  return sensor;
}

}  // namespace

Measurements read_measurements(const ConfigNode& node, const Plant& plant, double dt) {
  Measurements measurements;
  if (node.is_null())
    return measurements;
  if (!node.is_map()) {
    node.fail_expected(
        "a mapping from plant states to sensors {std_dev or band, delay, period} (null: not "
        "measured)");
  }
  measurements.declared = true;
  const auto states = names_of(plant.states());
  for (const auto& [name, entry] : node.entries()) {
    const std::size_t state = index_in(states, name, entry, "state");
    if (entry.is_null())
      continue;  // an override taking the sensor away
    if (!entry.is_map()) {
      entry.fail_expected(
          "a sensor {std_dev or band, delay, period} ({} for an ideal one, null for none)");
    }
    measurements.sensors.push_back(read_sensor(name, state, entry, dt));
  }
  std::sort(measurements.sensors.begin(), measurements.sensors.end(),
            [](const Sensor& a, const Sensor& b) { return a.state < b.state; });
  return measurements;
}

void read_loop_measurements(const ConfigNode& section, const Plant& plant, LoopSettings& loop) {
  if (const auto node = section.find("measurements"))
    loop.measurements = read_measurements(*node, plant, loop.dt);
}

}  // namespace gs::detail

namespace gs {

namespace {

std::string measured_names(const Measurements& m) {
  std::vector<std::string> names;
  for (const Sensor& s : m.sensors)
    names.push_back(s.name);
  return names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "));
}

}  // namespace

ConfigNode Experiment::measurements_node(std::size_t scenario, std::size_t sub_episode) const {
  const ConfigNode node = document_["scenarios"].entries()[scenario].second;
  if (auto subs = node.find("sub_episodes")) {
    if (auto own = subs->at(sub_episode).find("measurements"))
      return *own;
  }
  if (auto own = node.find("measurements"))
    return *own;
  return document_["loop"]["measurements"];
}

bool Experiment::has_noise() const {
  const auto noisy = [](const Measurements& m) {
    return m.declared && std::any_of(m.sensors.begin(), m.sensors.end(),
                                     [](const Sensor& s) { return s.noisy(); });
  };
  if (loop_.noise.active() || noisy(loop_.measurements))
    return true;
  return std::any_of(scenarios_.begin(), scenarios_.end(), [&](const Scenario& scenario) {
    return std::any_of(scenario.sub_episodes.begin(), scenario.sub_episodes.end(),
                       [&](const SubEpisode& sub) { return noisy(sub.measurements); });
  });
}

void Experiment::check_measured_observations() const {
  const Plant& plant = *plant_;
  for (std::size_t c = 0; c < prototypes_.size(); ++c) {
    // A controller with an estimator reads the estimate, whatever is measured; its estimator's
    // own check (check_estimator_measurements) has seen to the sensors.
    if (controllers_[c].estimator)
      continue;
    const auto observed = prototypes_[c]->observed_states();
    for (std::size_t s = 0; s < scenarios_.size(); ++s) {
      const Scenario& scenario = scenarios_[s];
      for (std::size_t i = 0; i < scenario.sub_episodes.size(); ++i) {
        const Measurements& m = scenario.sub_episodes[i].measurements;
        if (!m.declared)
          continue;
        for (std::size_t x = 0; x < plant.state_count(); ++x) {
          const bool reads =
              observed ? std::find(observed->begin(), observed->end(), x) != observed->end() : true;
          if (!reads || m.measures(x))
            continue;
          const std::string& variable = plant.states()[x].name;
          measurements_node(s, i).fail(
              observed ? fmt::format("controller '{}' ({}) reads state '{}', which is not "
                                     "measured here (measured: {})",
                                     controllers_[c].name, controllers_[c].plugin, variable,
                                     measured_names(m))
                       : fmt::format("controller '{}' ({}) reads every state, and state '{}' is "
                                     "not measured here (measured: {}): a controller that plans "
                                     "from the whole state needs every state measured, or an "
                                     "estimator that estimates the others from the measured "
                                     "ones (controllers.{}.estimator, e.g. {{plugin: ekf}})",
                                     controllers_[c].name, controllers_[c].plugin, variable,
                                     measured_names(m), controllers_[c].name));
        }
      }
    }
  }
}

}  // namespace gs
