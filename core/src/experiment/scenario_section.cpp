// The `scenarios:` section: named scenarios, each one episode or a list of sub-episodes, and the
// lookup of a scenario by name.

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "experiment_sections.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/schedule.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs {

using detail::index_in;
using detail::names_of;
using detail::read_named_values;

SubEpisode Experiment::parse_sub_episode(const ConfigNode& node) const {
  const Plant& plant = *plant_;
  SubEpisode sub;
  const ConfigNode steps = node["steps"];
  sub.steps = steps.as_size();
  if (sub.steps == 0)
    steps.fail("expected a positive number of steps, found 0");
  if (sub.steps > limits::episode_steps) {
    steps.fail(
        fmt::format("{} steps is more than the limit of {} per scenario "
                    "(limits::episode_steps)",
                    sub.steps, limits::episode_steps));
  }

  sub.initial_state = initial_state_;
  if (auto initial = node.find("initial_state")) {
    read_named_values(*initial, names_of(plant.states()), "state", sub.initial_state);
    check_state_ranges(*initial, sub.initial_state);
  }

  const ConfigNode setpoints = node["setpoints"];
  if (!setpoints.is_map())
    setpoints.fail_expected("a mapping from controlled states to schedules");
  setpoints.allow_only(loop_.controlled_names);
  for (const auto& name : loop_.controlled_names) {
    auto schedule = setpoints.find(name);
    if (!schedule)
      setpoints.fail(fmt::format("missing the setpoint of controlled state '{}'", name));
    sub.setpoints.push_back(parse_schedule(*schedule, sub.steps));
  }

  // The sub-episode's (and its scenario's, layered under it) limits over the loop's, key by key.
  if (auto own = node.find("constraints")) {
    const auto loop_constraints = document_["loop"].find("constraints");
    sub.constraints = detail::read_constraints(
        loop_constraints ? own->layered_over(*loop_constraints) : *own, plant);
  } else {
    sub.constraints = loop_.constraints;
  }
  if (auto own = node.find("measurements")) {
    const auto loop_measurements = document_["loop"].find("measurements");
    sub.measurements = detail::read_measurements(
        loop_measurements ? own->layered_over(*loop_measurements) : *own, plant, loop_.dt);
  } else {
    sub.measurements = loop_.measurements;
  }

  // The true plant's values over the nominal model's; a scenario's distributions are drawn per
  // rollout over them (parse_scenario).
  if (auto own = node.find("parameters")) {
    std::vector<double> values = loop_.parameters;
    if (detail::read_parameter_values(*own, plant, plant_.plugin_name(), values))
      sub.parameters = std::move(values);
  }

  const auto disturbance_names = names_of(plant.disturbances());
  for (const auto& d : plant.disturbances())
    sub.disturbances.emplace_back(d.nominal);
  if (auto disturbances = node.find("disturbances")) {
    if (!disturbances->is_map()) {
      disturbances->fail_expected("a mapping from disturbance names to schedules");
    }
    for (const auto& [key, entry] : disturbances->entries()) {
      sub.disturbances[index_in(disturbance_names, key, entry, "disturbance")] =
          parse_schedule(entry, sub.steps);
    }
  }
  return sub;
}

Scenario Experiment::parse_scenario(const std::string& name, const ConfigNode& node) const {
  node.allow_only({"description", "steps", "initial_state", "setpoints", "disturbances",
                   "constraints", "measurements", "parameters", "sub_episodes"});
  Scenario scenario;
  scenario.name = name;
  if (auto subs = node.find("sub_episodes")) {
    if (subs->size() == 0)
      subs->fail("expected at least one sub-episode");
    std::size_t total_steps = 0;
    for (std::size_t i = 0; i < subs->size(); ++i) {
      const ConfigNode entry = subs->at(i);
      entry.allow_only({"steps", "initial_state", "setpoints", "disturbances", "constraints",
                        "measurements", "parameters"});
      detail::check_sub_episode_parameters(entry, node);
      scenario.sub_episodes.push_back(parse_sub_episode(entry.layered_over(node)));
      total_steps += scenario.sub_episodes.back().steps;
      if (total_steps > limits::episode_steps) {
        entry.fail(
            fmt::format("the sub-episodes of scenario '{}' add up to more than the limit "
                        "of {} steps (limits::episode_steps)",
                        name, limits::episode_steps));
      }
    }
  } else {
    scenario.sub_episodes.push_back(parse_sub_episode(node));
  }
  align_constraints(scenario);
  if (auto parameters = node.find("parameters")) {
    scenario.sampled_parameters = detail::read_parameter_distributions(
        *parameters, *plant_, plant_.plugin_name(), loop_.parameters);
  }
  return scenario;
}

void Experiment::align_constraints(Scenario& scenario) const {
  const auto known = [&](const std::string& name) {
    return std::any_of(scenario.constraints.begin(), scenario.constraints.end(),
                       [&](const Constraint& c) { return c.name == name; });
  };
  // The loop's variables first, in their order, each with the first sub-episode's limits.
  for (const Constraint& declared : loop_.constraints) {
    for (const SubEpisode& sub : scenario.sub_episodes) {
      const auto it = std::find_if(sub.constraints.begin(), sub.constraints.end(),
                                   [&](const Constraint& c) { return c.name == declared.name; });
      if (it != sub.constraints.end() && !known(declared.name)) {
        scenario.constraints.push_back(*it);
        break;
      }
    }
  }
  for (const SubEpisode& sub : scenario.sub_episodes) {
    for (const Constraint& c : sub.constraints) {
      if (!known(c.name))
        scenario.constraints.push_back(c);
    }
  }
  for (SubEpisode& sub : scenario.sub_episodes)
    sub.constraints = detail::aligned_constraints(scenario.constraints, sub.constraints);
}

void Experiment::warn_outside_constraints(const ConfigNode& node, const Scenario& scenario) {
  for (std::size_t i = 0; i < scenario.sub_episodes.size(); ++i) {
    const SubEpisode& sub = scenario.sub_episodes[i];
    const std::string where =
        scenario.sub_episodes.size() == 1
            ? fmt::format("{}: scenario '{}'", node.location(), scenario.name)
            : fmt::format("{}: scenario '{}', sub-episode {}", node.location(), scenario.name, i);
    for (const Constraint& c : sub.constraints) {
      if (c.kind != ConstrainedKind::state || !c.limits_level())
        continue;
      if (c.violation(sub.initial_state[c.index]) > 0.0) {
        warnings_.push_back(fmt::format(
            "{}: the initial value of state '{}' is {}, outside its constraint (margin {:.6g})",
            where, c.name, sub.initial_state[c.index], c.margin(sub.initial_state[c.index])));
      }
      for (std::size_t j = 0; j < loop_.controlled_states.size(); ++j) {
        if (loop_.controlled_states[j] != c.index)
          continue;
        for (const double value : sub.setpoints[j].values()) {
          if (c.violation(value) > 0.0) {
            warnings_.push_back(fmt::format(
                "{}: the setpoint {} of state '{}' is outside its constraint (margin {:.6g}): "
                "tracking it violates the limit",
                where, value, c.name, c.margin(value)));
          }
        }
      }
    }
  }
}

void Experiment::parse_scenarios() {
  const ConfigNode node = document_["scenarios"];
  const auto entries = detail::named_entries(node, "scenarios");
  if (entries.size() > limits::scenarios) {
    node.fail(fmt::format("{} scenarios is more than the limit of {} (limits::scenarios)",
                          entries.size(), limits::scenarios));
  }
  scenarios_.reserve(entries.size());
  for (const auto& [name, scenario] : entries) {
    scenario.check_identifier(name, "the scenario name");
    scenario_index_.emplace(name, scenarios_.size());
    scenarios_.push_back(parse_scenario(name, scenario));
    warn_outside_constraints(scenario, scenarios_.back());
  }
}

const Scenario& Experiment::scenario(const std::string& name) const {
  if (auto found = scenario_index_.find(name); found != scenario_index_.end())
    return scenarios_[found->second];
  std::vector<std::string> names;
  for (const auto& s : scenarios_)
    names.push_back(s.name);
  const std::string nearest = nearest_name(name, names);
  throw ConfigError(fmt::format("no scenario named '{}'{} (scenarios: {})", name,
                                nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest),
                                fmt::join(names, ", ")));
}

}  // namespace gs

namespace gs {

void Experiment::check_constraint_outputs() const {
  std::vector<std::string> signals;
  for (const auto& prototype : prototypes_) {
    for (const auto& name : prototype->signal_names()) {
      if (std::find(signals.begin(), signals.end(), name) == signals.end())
        signals.push_back(name);
    }
  }
  const Plant& plant = *plant_;
  if (auto node = document_["loop"].find("constraints"))
    detail::check_constraint_outputs(*node, plant, signals);
  for (const auto& [name, scenario] : document_["scenarios"].entries()) {
    if (auto node = scenario.find("constraints"))
      detail::check_constraint_outputs(*node, plant, signals);
    if (auto subs = scenario.find("sub_episodes")) {
      for (std::size_t i = 0; i < subs->size(); ++i) {
        if (auto node = subs->at(i).find("constraints"))
          detail::check_constraint_outputs(*node, plant, signals);
      }
    }
  }
}

}  // namespace gs
