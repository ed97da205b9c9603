// The `loop:` section: its keys, the time step and the controlled states here, each other
// subsection in its own loop_<subsection>.cpp (experiment_sections.hpp).

#include <algorithm>

#include <fmt/format.h>

#include "experiment_sections.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/limits.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs {

namespace {

void read_time_step(const ConfigNode& section, LoopSettings& loop) {
  const ConfigNode dt = section["dt"];
  loop.dt = dt.as_double();
  if (loop.dt <= 0.0)
    dt.fail(fmt::format("expected a positive time step, found {}", loop.dt));
  if (loop.dt < limits::min_time_step) {
    dt.fail(fmt::format("a time step of {} is below the limit of {} (limits::min_time_step)",
                        loop.dt, limits::min_time_step));
  }
}

void read_controlled_states(const ConfigNode& section, const Plant& plant, LoopSettings& loop) {
  const auto state_names = detail::names_of(plant.states());
  const ConfigNode controlled = section["controlled"];
  if (controlled.size() == 0)
    controlled.fail("expected at least one controlled state");
  for (std::size_t i = 0; i < controlled.size(); ++i) {
    const ConfigNode entry = controlled.at(i);
    const std::string name = entry.as_string();
    if (std::find(loop.controlled_names.begin(), loop.controlled_names.end(), name) !=
        loop.controlled_names.end()) {
      entry.fail(fmt::format("'{}' is listed twice", name));
    }
    loop.controlled_states.push_back(detail::index_in(state_names, name, entry, "state"));
    loop.controlled_names.push_back(name);
  }
}

}  // namespace

void Experiment::parse_loop() {
  const ConfigNode node = document_["loop"];
  node.allow_only({"dt", "controlled", "cost", "noise", "warmup", "initial_inputs", "setpoint_lag",
                   "check_state_ranges", "input_delay", "constraints", "measurements"});
  loop_.check_state_ranges = node.get_bool("check_state_ranges", true);
  const Plant& plant = *plant_;
  read_time_step(node, loop_);
  read_controlled_states(node, plant, loop_);
  detail::read_loop_cost(node, plant, loop_);
  detail::read_loop_noise(node, plant, loop_);
  detail::read_loop_initial_inputs(node, plant, loop_);
  detail::read_loop_setpoint_lags(node, plant, loop_);
  detail::read_loop_input_delay(node, plant, loop_);
  detail::read_loop_constraints(node, plant, loop_);
  detail::read_loop_measurements(node, plant, loop_);

  control_loop_.dt = loop_.dt;
  control_loop_.controlled_names = loop_.controlled_names;
  control_loop_.controlled_states = loop_.controlled_states;
}

}  // namespace gs
