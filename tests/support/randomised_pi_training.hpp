#pragma once
// The first-order lag (K = 2, tau = 0.5) stepped to 1.5 under a PI loop trained by random search,
// noise off, with or without domain randomisation (training.randomise, docs/uncertainty.md): the
// drawn plants are the only thing random in the training. Shared by the training's own test and
// the distributed one.

#include <string>

namespace gs::testing {

/// The randomise entry of the tests: tau +-20 % (one std), K uniform in [1.5, 2.5].
inline constexpr const char* kRandomisedPlants =
    "{parameters: {tau: {relative: 0.2}, K: {uniform: {low: 1.5, high: 2.5}}}}";

/// The experiment (without plugin_paths); `randomise`: training.randomise's entry, if any.
inline std::string randomised_pi_training(const std::string& randomise) {
  return std::string(R"(plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
integrator: {method: dopri5}
loop: {dt: 0.1, controlled: [x]}
scenarios: {step: {steps: 20, setpoints: {x: 1.5}}}
controllers:
  pi:
    plugin: pid
    settings:
      loops: [{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0,
               bounds: {kp: [0, 10], tau_i: [0.05, 5], tau_d: [0, 0.01]}}]
    training:
      optimizer: random_search
      settings: {batch_size: 8}
      scenarios: [step]
      episodes: 2
      evaluations: 32
      noise: false
      seed: 3
)") + (randomise.empty() ? std::string() : "      randomise: " + randomise + "\n");
}

}  // namespace gs::testing
