// `loop.noise`: the distribution of the measurement noise, its scale per state (0 unless given)
// and whether it enters the state.

#include "experiment_sections.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs::detail {

void read_loop_noise(const ConfigNode& section, const Plant& plant, LoopSettings& loop) {
  loop.noise.scale.assign(plant.state_count(), 0.0);
  const auto noise = section.find("noise");
  if (!noise)
    return;
  noise->allow_only({"distribution", "scale", "enters_state"});
  const std::string distribution =
      noise->has("distribution")
          ? (*noise)["distribution"].as_choice({"none", "uniform", "gaussian"})
          : "uniform";
  loop.noise.distribution = distribution == "none"      ? NoiseDistribution::none
                            : distribution == "uniform" ? NoiseDistribution::uniform
                                                        : NoiseDistribution::gaussian;
  if (auto scale = noise->find("scale")) {
    read_named_values(*scale, names_of(plant.states()), "state", loop.noise.scale);
    for (const auto& key : scale->keys())
      require_non_negative((*scale)[key], (*scale)[key].as_double());
  }
  loop.noise.enters_state = noise->get_bool("enters_state", false);
}

}  // namespace gs::detail
