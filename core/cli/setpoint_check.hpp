#pragma once
// The unreachable-setpoint warning of validate, simulate, evaluate and run
// (gainsched/engine/analysis/setpoint_reachability.hpp), and its --no-setpoint-check flag.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace gs {
class Experiment;
struct Scenario;
}  // namespace gs

namespace gs::cli {

/// Adds --no-setpoint-check (stored in `skip`) to `command`.
void add_setpoint_check_flag(CLI::App& command, bool& skip);

/// Unless `skip`, prints "warning: ..." to stderr for every constant setpoint of `scenarios`
/// (every scenario of the experiment when empty) that is not a reachable steady state, the
/// pairing from `controller` when it has loops.
void warn_unreachable_setpoints(const Experiment& experiment,
                                const std::vector<const Scenario*>& scenarios,
                                const std::string& controller, bool skip);

}  // namespace gs::cli
