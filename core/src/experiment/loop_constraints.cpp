// `loop.constraints`: the limits of plant variables (docs/constraints.md), and the overrides a
// scenario or sub-episode writes over them.
//
// In `loop:` rather than at the top level because the loop is what measures and enforces them,
// next to the input bounds it clamps; a scenario or sub-episode may write its own
// `constraints:` over them, key by key (a tighter limit in one phase, `max: null` lifting one).

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "experiment_sections.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs::detail {

namespace {

std::optional<double> read_limit(const ConfigNode& entry, std::string_view key) {
  const auto limit = entry.find(key);
  if (!limit || limit->is_null())
    return std::nullopt;
  return limit->as_double();
}

// A state or an input of the plant, else (to be checked against the controllers' signals once
// they are loaded) an output.
Constraint resolve_variable(const std::string& name, const Plant& plant) {
  Constraint constraint;
  constraint.name = name;
  const auto states = names_of(plant.states());
  const auto inputs = names_of(plant.inputs());
  if (const auto it = std::find(states.begin(), states.end(), name); it != states.end()) {
    constraint.kind = ConstrainedKind::state;
    constraint.index = static_cast<std::size_t>(it - states.begin());
  } else if (const auto in = std::find(inputs.begin(), inputs.end(), name); in != inputs.end()) {
    constraint.kind = ConstrainedKind::input;
    constraint.index = static_cast<std::size_t>(in - inputs.begin());
  } else {
    constraint.kind = ConstrainedKind::output;
  }
  return constraint;
}

}  // namespace

Constraint read_constraint(const std::string& name, const ConfigNode& entry, const Plant& plant) {
  if (!entry.is_map())
    entry.fail_expected("a mapping with min, max, max_rate and type");
  entry.allow_only({"min", "max", "max_rate", "type"});
  Constraint constraint = resolve_variable(name, plant);
  constraint.min = read_limit(entry, "min");
  constraint.max = read_limit(entry, "max");
  constraint.max_rate = read_limit(entry, "max_rate");
  if (const auto type = entry.find("type"); type && !type->is_null())
    constraint.hard = type->as_choice({"hard", "soft"}) == "hard";
  try {
    constraint.check();
  } catch (const ConfigError& e) {
    entry.fail(e.what());
  }
  return constraint;
}

std::vector<Constraint> read_constraints(const ConfigNode& node, const Plant& plant) {
  std::vector<Constraint> constraints;
  if (node.is_null())
    return constraints;
  if (!node.is_map())
    node.fail_expected("a mapping from plant variables to limits {min, max, max_rate, type}");
  for (const auto& [name, entry] : node.entries())
    constraints.push_back(read_constraint(name, entry, plant));
  return constraints;
}

void read_loop_constraints(const ConfigNode& section, const Plant& plant, LoopSettings& loop) {
  if (const auto node = section.find("constraints"))
    loop.constraints = read_constraints(*node, plant);
}

std::vector<Constraint> aligned_constraints(const std::vector<Constraint>& variables,
                                            const std::vector<Constraint>& in_force) {
  std::vector<Constraint> aligned;
  aligned.reserve(variables.size());
  for (const Constraint& variable : variables) {
    const auto it = std::find_if(in_force.begin(), in_force.end(),
                                 [&](const Constraint& c) { return c.name == variable.name; });
    if (it != in_force.end()) {
      aligned.push_back(*it);
    } else {
      Constraint unlimited = variable;
      unlimited.min = std::nullopt;
      unlimited.max = std::nullopt;
      unlimited.max_rate = std::nullopt;
      aligned.push_back(std::move(unlimited));
    }
  }
  return aligned;
}

void check_constraint_outputs(const ConfigNode& node, const Plant& plant,
                              const std::vector<std::string>& signals) {
  if (!node.is_map())
    return;
  for (const auto& [name, entry] : node.entries()) {
    if (resolve_variable(name, plant).kind != ConstrainedKind::output)
      continue;
    if (std::find(signals.begin(), signals.end(), name) != signals.end())
      continue;
    std::vector<std::string> candidates = names_of(plant.states());
    const auto inputs = names_of(plant.inputs());
    candidates.insert(candidates.end(), inputs.begin(), inputs.end());
    candidates.insert(candidates.end(), signals.begin(), signals.end());
    const std::string nearest = nearest_name(name, candidates);
    entry.fail(
        fmt::format("no state, input or controller signal is named '{}'{} (states: {}; inputs: {}; "
                    "signals: {})",
                    name, nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest),
                    fmt::join(names_of(plant.states()), ", "), fmt::join(inputs, ", "),
                    signals.empty() ? "none" : fmt::format("{}", fmt::join(signals, ", "))));
  }
}

}  // namespace gs::detail
