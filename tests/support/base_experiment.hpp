#pragma once
// A small valid experiment around the first_order plant (x' = (K u - x) / tau, K = 1, tau = 0.5)
// with one PID, two scenarios and a run section: the base that tests of refused files edit one
// line of.

#include <string>
#include <string_view>

#include <gtest/gtest.h>

namespace gs::testing {

inline const std::string kBaseExperiment = R"(name: base
plant:
  plugin: first_order
  parameters: {K: 1.0, tau: 0.5}
integrator: {method: dp45, rtol: 1.0e-8, atol: 1.0e-8}
loop:
  dt: 0.1
  controlled: [x]
  cost:
    setpoint_error: {x: 1.0}
    input_change: {u: 0.01}
  noise:
    distribution: gaussian
    scale: {x: 0.01}
scenarios:
  s1:
    steps: 50
    setpoints: {x: {blocks: [1.0, 2.0], block_steps: 25}}
  s2:
    steps: 30
    setpoints: {x: 0.5}
controllers:
  p1:
    plugin: pid
    settings:
      loops:
        - {measured: x, input: u, kp: 0.71, tau_i: 0.5, tau_d: 0.0,
           bounds: {kp: [0, 3], tau_i: [0.05, 3], tau_d: [0, 0.5]}}
    training:
      optimizer: random_search
      settings: {batch_size: 10}
      scenarios: [s1]
      evaluations: 100
run:
  test_scenarios: [s1, s2]
  seeds: 2
  reps: 3
)";

/// `text` with the first occurrence of `from` (which must occur) replaced by `to`.
inline std::string replaced(std::string text, std::string_view from, std::string_view to) {
  const auto at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no '" << from << "' in:\n" << text;
    return text;
  }
  text.replace(at, from.size(), to);
  return text;
}

/// The base experiment with the first occurrence of `from` replaced by `to`.
inline std::string base_with(std::string_view from, std::string_view to) {
  return replaced(kBaseExperiment, from, to);
}

}  // namespace gs::testing
