#include "gainsched/observation_features.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/plant.hpp"

namespace gs {

namespace {

template <class Resolve>
auto read_features(const ConfigNode& node, Resolve resolve) {
  struct Entry {
    std::string name;
    std::size_t index;
    double low;
    double high;
  };
  std::vector<Entry> entries;
  if (!node.is_map())
    node.fail_expected("a mapping from names to [low, high]");
  for (const auto& name : node.keys()) {
    const ConfigNode range = node[name];
    const auto bounds = range.as_range();
    entries.push_back({name, resolve(name, range), bounds[0], bounds[1]});
  }
  return entries;
}

}  // namespace

ObservationFeatures::ObservationFeatures(const ConfigNode& node, const Plant& plant,
                                         const ControlLoop& loop) {
  node.allow_only({"history", "measurements", "setpoints"});
  const ConfigNode history = node["history"];
  history_ = history.as_size();
  if (history_ == 0)
    history.fail("expected a history of at least 1 step, found 0");
  if (history_ > limits::history_steps) {
    history.fail(
        fmt::format("a history of {} steps is more than the limit of {} "
                    "(limits::history_steps)",
                    history_, limits::history_steps));
  }
  if (auto measurements = node.find("measurements")) {
    for (auto& e : read_features(*measurements, [&](const std::string&name, const ConfigNode&at) {
           try {
             return plant.state_index(name);
           } catch (const std::exception& error) {
             at.fail(error.what());
           }
         })) {
      measured_.push_back({e.name, e.index, e.low, e.high});
    }
  }
  if (auto setpoints = node.find("setpoints")) {
    for (auto& e : read_features(*setpoints, [&](const std::string&name, const ConfigNode&at) {
           return loop.controlled_index(name, at);
         })) {
      setpoints_.push_back({e.name, e.index, e.low, e.high});
    }
  }
  if (measured_.empty() && setpoints_.empty()) {
    node.fail("an observation needs at least one measurement or setpoint");
  }
}

std::vector<std::string> ObservationFeatures::names() const {
  std::vector<std::string> names;
  const auto lag = [](std::size_t age) {
    return age == 0 ? std::string("[k]") : fmt::format("[k-{}]", age);
  };
  for (std::size_t age = 0; age < history_; ++age) {
    for (const auto& f : measured_)
      names.push_back(f.name + lag(age));
  }
  for (std::size_t age = 0; age < history_; ++age) {
    for (const auto& f : setpoints_)
      names.push_back(f.name + "_sp" + lag(age));
  }
  return names;
}

void ObservationFeatures::compute(const Observation& observation,
                                  std::span<double> features) const {
  std::size_t out = 0;
  for (std::size_t age = 0; age < history_; ++age) {
    const auto measurement = observation.measurement(age);
    for (const auto& f : measured_) {
      features[out++] = (measurement[f.index] - f.low) / (f.high - f.low);
    }
  }
  for (std::size_t age = 0; age < history_; ++age) {
    const auto setpoint = observation.shown_setpoint(age);
    for (const auto& f : setpoints_) {
      features[out++] = (setpoint[f.index] - f.low) / (f.high - f.low);
    }
  }
}

}  // namespace gs

namespace gs {

std::vector<std::size_t> ObservationFeatures::observed_states() const {
  std::vector<std::size_t> states;
  for (const Feature& f : measured_) {
    if (std::find(states.begin(), states.end(), f.index) == states.end())
      states.push_back(f.index);
  }
  return states;
}

}  // namespace gs
