#pragma once
// Setpoints the plant cannot hold at steady state. Each constant stretch of a sub-episode's
// setpoints (a step schedule's every value, from the step it takes effect) is checked with the
// operating-point solver (engine/design/operating_points.hpp): the pairing of a PID-type controller
// (one with `loops:`), every other input held at loop.initial_inputs, the sub-episode's
// disturbances at step 0, the loop's parameters. The tuple of setpoints is first solved directly
// from the steady state the plant reaches with its nominal inputs; when that fails, each controlled
// variable in turn is walked from there towards its setpoint (the others held at theirs), in halved
// sub-steps, and a variable whose walk stops short is reported with the extreme value its branch
// reached and the inputs there (at a fold of the steady-state map, such as the maximum of Cb on the
// paper's CSTR, or where an input meets its bound). A tuple is solved once, however many
// sub-episodes ask for it.
//
// The check is advice: a plant whose steady states the solver cannot compute (one with its own
// solver) and a controller without `loops:` are skipped silently, and a variable is not judged
// when the solver finds no starting point for its walk.

#include <cstddef>
#include <string>
#include <vector>

namespace gs {

class Experiment;
struct Scenario;

struct UnreachableSetpoint {
  std::string scenario;
  std::size_t sub_episode = 0;
  std::size_t from_step = 0;  ///< the step the setpoint takes effect
  std::string variable;
  double setpoint = 0.0;
  bool above = true;       ///< the setpoint is above the largest reachable value (else below the
                           ///< smallest)
  double reachable = 0.0;  ///< the extreme value the branch reached
  std::vector<double> inputs;  ///< every input there
  std::string message;         ///< the whole warning, without "warning: "
};

/// The unreachable constant setpoints of `scenarios`, the pairing from `controller` when it has
/// loops, else from the experiment's first controller with loops.
std::vector<UnreachableSetpoint> unreachable_setpoints(
    const Experiment& experiment, const std::vector<const Scenario*>& scenarios,
    const std::string& controller = "");

}  // namespace gs
