// A controller's `estimator:` (docs/estimation.md#estimators-in-the-loop): the estimator plugin
// the closed loop runs before the controller, built on the loop's sensors, and the check that
// every scenario measures what that estimator is told is measured.

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "experiment_sections.hpp"
#include "gainsched/engine/experiment/experiment.hpp"

namespace gs {

using detail::create_plugin;
using detail::empty_settings;
using detail::plugin_reference;

namespace {

std::string state_list(const Plant& plant, const std::vector<std::size_t>& states) {
  std::vector<std::string> names;
  for (const std::size_t x : states)
    names.push_back(plant.states()[x].name);
  return names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "));
}

std::vector<std::size_t> measured_states(const Plant& plant, const Measurements& m) {
  std::vector<std::size_t> states;
  for (std::size_t x = 0; x < plant.state_count(); ++x) {
    if (m.measures(x))
      states.push_back(x);
  }
  return states;
}

}  // namespace

PluginPtr<Estimator> Experiment::parse_estimator(const ControllerSpec& spec) const {
  if (!spec.estimator)
    return {};
  const ConfigNode& section = *spec.estimator;
  if (!section.is_map())
    section.fail_expected("an estimator {plugin: NAME, settings: {...}}");
  section.allow_only({"plugin", "settings"});
  const ConfigNode settings = section.find("settings").value_or(empty_settings(section));
  const std::string plugin_ref = plugin_reference(section["plugin"]);
  PluginPtr<Estimator> estimator = create_plugin(section["plugin"], [&] {
    return loader_->create_estimator(
        plugin_ref, EstimatorArgs{settings, *plant_, control_loop_, estimator_measurements_, &loop_,
                                  &integrator_});
  });
  check_estimator_measurements(spec);
  return estimator;
}

void Experiment::check_estimator_measurements(const ControllerSpec& spec) const {
  const Plant& plant = *plant_;
  const std::vector<std::size_t>& model = estimator_measurements_.states;
  for (std::size_t s = 0; s < scenarios_.size(); ++s) {
    const Scenario& scenario = scenarios_[s];
    for (std::size_t i = 0; i < scenario.sub_episodes.size(); ++i) {
      const std::vector<std::size_t> measured =
          measured_states(plant, scenario.sub_episodes[i].measurements);
      if (measured == model)
        continue;
      measurements_node(s, i).fail(fmt::format(
          "scenario '{}', sub-episode {} measures {}, but controller '{}' has an estimator ({}) "
          "built on the loop's sensors, which measure {}: an estimator is told once what is "
          "measured, so a scenario may change a sensor's noise, delay or period, not which "
          "states are measured",
          scenario.name, i, state_list(plant, measured), spec.name,
          (*spec.estimator)["plugin"].as_string(), state_list(plant, model)));
    }
  }
}

PluginPtr<Estimator> Experiment::create_estimator(const std::string& name) const {
  const ControllerSpec& spec = controller_spec(name);
  const auto index = static_cast<std::size_t>(&spec - controllers_.data());
  const PluginPtr<Estimator>& prototype = estimator_prototypes_[index];
  return prototype ? clone_estimator(prototype) : PluginPtr<Estimator>{};
}

}  // namespace gs
