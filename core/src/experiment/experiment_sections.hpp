#pragma once
// What the files that read an experiment's sections share (Experiment is one class over several
// files: experiment.cpp, plant_section.cpp, loop_section.cpp, scenario_section.cpp,
// controller_section.cpp), and the readers of the subsections of `loop:`. Internal to the core.
//
// A subsection of `loop:` is one reader in its own loop_<subsection>.cpp, declared here with the
// signature of the others, and one call in Experiment::parse_loop (loop_section.cpp), which also
// lists its key.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/loop_settings.hpp"
#include "gainsched/parameter_distribution.hpp"
#include "gainsched/plant.hpp"

namespace gs::detail {

inline void require_non_negative(const ConfigNode& node, double value) {
  if (value < 0.0)
    node.fail(fmt::format("expected a non-negative number, found {}", value));
}

/// A plugin name as written, or, when it is a path (has a '/' or ends in .so), that path
/// relative to the file it is written in.
std::string plugin_reference(const ConfigNode& plugin);

/// Finding or checking a plugin failed because of what the file says: report it there.
template <class Create>
auto create_plugin(const ConfigNode& plugin_key, Create&& create) {
  try {
    return create();
  } catch (const PluginFailure&) {
    throw;  // the plugin's own code failed: not a problem of the file
  } catch (const PluginError& e) {
    plugin_key.fail(e.what());
  }
}

/// The settings of a section that has none, located at the section.
ConfigNode empty_settings(const ConfigNode& owner);

/// The entries of `section`, a mapping of named `what` ("scenarios", "controllers"), refused
/// unless it has at least one.
std::vector<std::pair<std::string, ConfigNode>> named_entries(const ConfigNode& section,
                                                              std::string_view what);

// The readers of `loop:`'s subsections, in the order parse_loop calls them (a later one may
// depend on an earlier one's result). Each gets the whole `loop:` section, finds its own keys
// and sets its part of `loop`, defaults included.

/// `cost:` the weights of the setpoint errors and of the input changes.
void read_loop_cost(const ConfigNode& section, const Plant& plant, LoopSettings& loop);
/// `noise:` the measurement noise of each state.
void read_loop_noise(const ConfigNode& section, const Plant& plant, LoopSettings& loop);
/// `warmup:` and `initial_inputs:` what the inputs are before the controller acts.
void read_loop_initial_inputs(const ConfigNode& section, const Plant& plant, LoopSettings& loop);
/// `setpoint_lag:` how many steps late the controller sees the setpoints.
void read_loop_setpoint_lags(const ConfigNode& section, const Plant& plant, LoopSettings& loop);
/// `input_delay:` the dead time of each input, in steps.
void read_loop_input_delay(const ConfigNode& section, const Plant& plant, LoopSettings& loop);
/// `constraints:` the limits of plant variables (loop_constraints.cpp).
void read_loop_constraints(const ConfigNode& section, const Plant& plant, LoopSettings& loop);
/// `measurements:` the sensors (loop_measurements.cpp); after `dt:`, whose multiple a sampling
/// period must be.
void read_loop_measurements(const ConfigNode& section, const Plant& plant, LoopSettings& loop);

/// A `measurements:` mapping {state: {std_dev | band, delay, period} or null} (a null mapping:
/// none declared), also written in scenarios and sub-episodes.
Measurements read_measurements(const ConfigNode& node, const Plant& plant, double dt);

// Constraints (loop_constraints.cpp), also written in scenarios and sub-episodes.

/// One variable's limits {min, max, max_rate, type: hard|soft}: a plant state or input, else an
/// output (a controller's signal, checked by check_constraint_outputs once they are loaded).
Constraint read_constraint(const std::string& name, const ConfigNode& entry, const Plant& plant);
/// A `constraints:` mapping (null: none).
std::vector<Constraint> read_constraints(const ConfigNode& node, const Plant& plant);
/// `in_force` in the order of `variables`, a variable missing from it without any limit.
std::vector<Constraint> aligned_constraints(const std::vector<Constraint>& variables,
                                            const std::vector<Constraint>& in_force);
/// Refuses, at its entry, a variable of the `constraints:` mapping `node` that is no state, no
/// input and none of `signals` (the signals of every controller of the experiment).
void check_constraint_outputs(const ConfigNode& node, const Plant& plant,
                              const std::vector<std::string>& signals);

// Plant parameters of scenarios and sub-episodes (scenario_parameters.cpp, docs/uncertainty.md).

/// Refuses, at `where`, a value of parameter `info` that is outside its declared range.
void check_parameter_range(const ConfigNode& where, const ParameterInfo& info, double value,
                           const std::string& plant_name);
/// The {name: number} entries of a `parameters:` mapping into `values` (one per plant
/// parameter), each checked against its range; the {name: {distribution}} entries are left to
/// read_parameter_distributions. Returns whether any value was given.
bool read_parameter_values(const ConfigNode& node, const Plant& plant,
                           const std::string& plant_name, std::vector<double>& values);
/// The {name: {normal | uniform | lognormal | relative}} entries of a scenario's `parameters:`,
/// each truncated to its parameter's declared range; `nominal` (loop.parameters) is what a
/// relative one is relative to.
std::vector<ParameterDistribution> read_parameter_distributions(const ConfigNode& node,
                                                                const Plant& plant,
                                                                const std::string& plant_name,
                                                                const std::vector<double>& nominal);
/// Refuses a distribution in a sub-episode's `parameters:` (`entry`, before it is layered over
/// its `scenario`) and a value for a parameter the scenario draws.
void check_sub_episode_parameters(const ConfigNode& entry, const ConfigNode& scenario);

}  // namespace gs::detail
