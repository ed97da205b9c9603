#pragma once
// An experiment around a first-order test plant (x' = -x + u, one input u in [-10, 10]: the
// fragile and faulty_node plugins of tests/support/plugins) under one PID loop, stepped from
// 0 to 4: the small training that tests of failed evaluations share.

#include <string>

namespace gs::testing {

/// `plant`: the plant plugin's name, found in `plugin_dir`; `training`: controller p's training
/// section, in flow style; `rest`: appended as it is (a `run:` section, say).
inline std::string first_order_pid_experiment(const std::string& plugin_dir,
                                              const std::string& plant, const std::string& training,
                                              const std::string& rest = "") {
  return "plugin_paths: [\"" + plugin_dir + "\"]\n" + "plant: {plugin: " + plant + "}\n" + R"(
integrator: {method: dopri5}
loop: {dt: 0.5, controlled: [x]}
scenarios:
  step: {steps: 20, setpoints: {x: {steps: [0, 5], values: [0, 4]}}}
controllers:
  p:
    plugin: pid
    settings:
      loops: [{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0,
               bounds: {kp: [0, 20], tau_i: [0.1, 5], tau_d: [0, 0.1]}}]
    training: )" +
         training + "\n" + rest;
}

}  // namespace gs::testing
