// `loop.warmup` and `loop.initial_inputs`: the inputs held for the warm-up steps and the inputs
// "applied" before step 0 (the warm-up's, else the plant's nominal ones, unless given), each
// inside the input's bounds.

#include <cmath>

#include <fmt/format.h>

#include "experiment_sections.hpp"
#include "gainsched/limits.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs::detail {

namespace {

void check_input_bounds(const Plant& plant, const std::vector<double>& values,
                        const ConfigNode& where, const char* what) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto& info = plant.inputs()[i];
    if (values[i] < info.lower || values[i] > info.upper) {
      where.fail(fmt::format("{} of input '{}' is {}, outside its bounds [{}, {}]", what, info.name,
                             values[i], info.lower, info.upper));
    }
  }
}

}  // namespace

void read_loop_initial_inputs(const ConfigNode& section, const Plant& plant, LoopSettings& loop) {
  const auto input_names = names_of(plant.inputs());
  if (auto warmup = section.find("warmup")) {
    warmup->allow_only({"steps", "inputs", "repeat_history"});
    loop.warmup_steps = warmup->get_size("steps", 0);
    if (loop.warmup_steps > limits::history_steps) {
      (*warmup)["steps"].fail(
          fmt::format("a warm-up of {} steps is more than the limit of {} (limits::history_steps)",
                      loop.warmup_steps, limits::history_steps));
    }
    loop.warmup_repeats_history = warmup->get_bool("repeat_history", false);
    if (loop.warmup_steps > 0) {
      const ConfigNode inputs = (*warmup)["inputs"];
      loop.warmup_inputs.assign(plant.input_count(), std::nan(""));
      read_named_values(inputs, input_names, "input", loop.warmup_inputs);
      for (std::size_t i = 0; i < plant.input_count(); ++i) {
        if (std::isnan(loop.warmup_inputs[i])) {
          inputs.fail(fmt::format("missing the warm-up value of input '{}' (every input needs one)",
                                  input_names[i]));
        }
      }
    }
  }
  loop.initial_inputs = loop.warmup_steps > 0 ? loop.warmup_inputs : plant.nominal_inputs();
  if (auto initial = section.find("initial_inputs")) {
    read_named_values(*initial, input_names, "input", loop.initial_inputs);
  }
  if (loop.warmup_steps > 0)
    check_input_bounds(plant, loop.warmup_inputs, section["warmup"], "the warm-up value");
  check_input_bounds(plant, loop.initial_inputs, section.find("initial_inputs").value_or(section),
                     "the initial value");
}

}  // namespace gs::detail
