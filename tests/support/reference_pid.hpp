#pragma once
// The reference's static PID gains (Cb by Tc, V by Fin) with the search bounds of
// examples/cstr_paper/static_pid.yaml, as the `loops:` entry of a pid controller's settings.

#include <string>

namespace gs::testing {

/// One line in YAML flow style, so it reads the same at any indentation:
/// `"    settings:\n      " + kReferencePidLoops + "\n"`.
inline const std::string kReferencePidLoops =
    "loops: ["
    "{measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83, "
    "bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}, "
    "{measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08, "
    "bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}]";

}  // namespace gs::testing
