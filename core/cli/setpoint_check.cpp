#include "setpoint_check.hpp"

#include <cstdio>

#include "gainsched/engine/analysis/setpoint_reachability.hpp"
#include "gainsched/engine/experiment/experiment.hpp"

namespace gs::cli {

void add_setpoint_check_flag(CLI::App& command, bool& skip) {
  command.add_flag("--no-setpoint-check", skip,
                   "Do not check the scenarios' constant setpoints against the plant's steady "
                   "states");
}

void warn_unreachable_setpoints(const Experiment& experiment,
                                const std::vector<const Scenario*>& scenarios,
                                const std::string& controller, bool skip) {
  if (skip)
    return;
  std::vector<const Scenario*> checked = scenarios;
  if (checked.empty()) {
    for (const auto& scenario : experiment.scenarios())
      checked.push_back(&scenario);
  }
  for (const auto& r : unreachable_setpoints(experiment, checked, controller))
    std::fprintf(stderr, "warning: %s\n", r.message.c_str());
}

}  // namespace gs::cli
