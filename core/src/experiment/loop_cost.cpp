// `loop.cost`: the weights of the setpoint errors (one per controlled state, 1 unless given) and
// of the input changes (one per input, 0 unless given).

#include "experiment_sections.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs::detail {

void read_loop_cost(const ConfigNode& section, const Plant& plant, LoopSettings& loop) {
  loop.cost.setpoint_error.assign(loop.controlled_names.size(), 1.0);
  loop.cost.input_change.assign(plant.input_count(), 0.0);
  const auto cost = section.find("cost");
  if (!cost)
    return;
  cost->allow_only({"setpoint_error", "input_change"});
  if (auto weights = cost->find("setpoint_error")) {
    weights->allow_only(loop.controlled_names);
    for (std::size_t j = 0; j < loop.controlled_names.size(); ++j) {
      if (auto w = weights->find(loop.controlled_names[j])) {
        loop.cost.setpoint_error[j] = w->as_double();
        require_non_negative(*w, loop.cost.setpoint_error[j]);
      }
    }
  }
  if (auto weights = cost->find("input_change")) {
    read_named_values(*weights, names_of(plant.inputs()), "input", loop.cost.input_change);
    for (const auto& key : weights->keys()) {
      require_non_negative((*weights)[key], (*weights)[key].as_double());
    }
  }
}

}  // namespace gs::detail
