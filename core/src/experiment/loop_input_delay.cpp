// `loop.input_delay`: the dead time of each input, in steps (0 unless given).

#include <fmt/format.h>

#include "experiment_sections.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs::detail {

void read_loop_input_delay(const ConfigNode& section, const Plant& plant, LoopSettings& loop) {
  const auto delay = section.find("input_delay");
  if (!delay || delay->is_null())
    return;
  if (!delay->is_map())
    delay->fail_expected("a mapping from input names to delays in steps");
  // A dead time is a ring buffer of that many steps per loop: refuse sizes that are typos.
  constexpr std::size_t max_steps = 100000;
  const auto input_names = names_of(plant.inputs());
  loop.input_delay.assign(plant.input_count(), 0);
  for (const auto& [key, entry] : delay->entries()) {
    const std::size_t steps = entry.as_size();
    if (steps > max_steps) {
      entry.fail(fmt::format("expected a delay of at most {} steps, found {}", max_steps, steps));
    }
    loop.input_delay[index_in(input_names, key, entry, "input")] = steps;
  }
}

}  // namespace gs::detail
