// The `plant:` section: the plant plugin, its parameters and initial state, and the checks of
// what the plant declares (its variables' names and ranges) and of the initial steady state.

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "experiment_sections.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/experiment/identifier.hpp"
#include "gainsched/plant_derivatives.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs {

using detail::create_plugin;
using detail::empty_settings;
using detail::names_of;
using detail::plugin_reference;
using detail::read_named_values;

void Experiment::parse_plant() {
  const ConfigNode node = document_["plant"];
  node.allow_only({"plugin", "parameters", "initial_state", "settings"});
  const ConfigNode plugin = node["plugin"];
  const std::string plugin_ref = plugin_reference(plugin);
  const ConfigNode settings = node.find("settings").value_or(empty_settings(node));
  plant_ =
      create_plugin(plugin, [&] { return loader_->create_plant(plugin_ref, PlantArgs{settings}); });

  check_plant_names(plugin);
  loop_.parameters = plant_->default_parameters();
  if (auto parameters = node.find("parameters")) {
    read_named_values(*parameters, names_of(plant_->parameters()), "parameter", loop_.parameters);
    if (parameters->is_map()) {
      for (const auto& [key, entry] : parameters->entries()) {
        const std::size_t index = plant_->parameter_index(key);
        detail::check_parameter_range(entry, plant_->parameters()[index], loop_.parameters[index],
                                      plant_.plugin_name());
      }
    }
  }
  initial_state_ = plant_->default_initial_state();
  if (auto initial = node.find("initial_state")) {
    if (initial->is_sequence()) {
      if (initial->size() != plant_->state_count()) {
        initial->fail(fmt::format("expected {} values (one per state: {}), found {}",
                                  plant_->state_count(),
                                  fmt::join(names_of(plant_->states()), ", "), initial->size()));
      }
      initial_state_ = initial->as_doubles();
    } else {
      read_named_values(*initial, names_of(plant_->states()), "state", initial_state_);
    }
    check_state_ranges(*initial, initial_state_);
  }
  loop_.initial_state = initial_state_;
}

void Experiment::check_plant_names(const ConfigNode& plugin) const {
  const auto refuse = [&](const std::string& what, const std::string& name,
                          const std::string& problem) {
    plugin.fail(fmt::format("plant plugin '{}' declares {} '{}', which {}", plant_.plugin_name(),
                            what, name, problem));
  };
  // The columns that gainsched's CSV files (trajectories, steady states, bands) add themselves.
  static const std::array<std::string_view, 9> built_in{
      "sub_episode", "step", "time", "cost", "seed", "converged", "residual", "t_start", "t_end"};
  const auto check = [&](const std::string& what, const std::vector<std::string>& names) {
    for (const auto& name : names) {
      if (const std::string problem = identifier_problem(name); !problem.empty())
        refuse(what, name, problem);
      if (std::find(built_in.begin(), built_in.end(), name) != built_in.end()) {
        refuse(what, name,
               fmt::format("is the name of a column gainsched writes itself ({})",
                           fmt::join(built_in, ", ")));
      }
    }
  };
  check("a state", names_of(plant_->states()));
  check("an input", names_of(plant_->inputs()));
  check("a disturbance", names_of(plant_->disturbances()));
  check("a parameter", names_of(plant_->parameters()));
}

void Experiment::check_state_ranges(const ConfigNode& where,
                                    const std::vector<double>& state) const {
  for (std::size_t i = 0; i < state.size(); ++i) {
    const StateInfo& info = plant_->states()[i];
    if (!std::isfinite(state[i]) || state[i] < info.lower || state[i] > info.upper) {
      where.fail(
          fmt::format("the initial value of state '{}' is {}, outside its range [{}, {}] "
                      "declared by plant '{}'",
                      info.name, state[i], info.lower, info.upper, plant_.plugin_name()));
    }
  }
}

void Experiment::check_initial_steady_state() {
  const Plant& plant = *plant_;
  const auto disturbances = plant.nominal_disturbances();
  std::vector<double> rates(plant.state_count(), 0.0);
  const PlantInputs held{loop_.initial_inputs, disturbances, loop_.parameters};
  // A plant that throws here fails in the first step of a run too, where the engine reports it
  // with the scenario and step (rates stay 0: no warning takes that report's place).
  const std::string nonfinite = nonfinite_rate(plant, initial_state_, held, rates);
  const ConfigNode where = document_["plant"].find("initial_state").value_or(document_["plant"]);
  if (!nonfinite.empty()) {
    where.fail(
        fmt::format("{} at the initial state under the initial inputs: check "
                    "plant.parameters and plant.initial_state",
                    nonfinite));
  }
  std::size_t worst = 0;
  double worst_relative = 0.0;
  for (std::size_t i = 0; i < rates.size(); ++i) {
    // Relative to the state's own size, so that units do not matter; a state at 0 counts in
    // its own unit.
    const double scale = initial_state_[i] != 0.0 ? std::abs(initial_state_[i]) : 1.0;
    const double relative = std::abs(rates[i]) / scale;
    if (relative > worst_relative) {
      worst_relative = relative;
      worst = i;
    }
  }
  // Drifting by more than a millionth of the state per control step is not a steady state.
  constexpr double steady_tolerance = 1e-6;
  if (worst_relative * loop_.dt > steady_tolerance) {
    warnings_.push_back(fmt::format(
        "{}: the initial state is not a steady state under the initial inputs: state '{}' moves "
        "at |dx/dt| = {:.3g} ({:.3g} of its value per unit of time, {:.3g} per step of dt = {})",
        where.location(), plant.states()[worst].name, std::abs(rates[worst]), worst_relative,
        worst_relative * loop_.dt, loop_.dt));
  }
}

}  // namespace gs
