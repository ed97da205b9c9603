#include "gainsched/pid_settings.hpp"

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "gainsched/plant.hpp"

namespace gs {

PidOptions read_pid_options(const ConfigNode& settings) {
  PidOptions options;
  if (auto form = settings.find("form")) {
    options.form = form->as_choice({"velocity", "position"}) == "velocity" ? PidForm::velocity
                                                                           : PidForm::position;
  }
  if (auto sign = settings.find("derivative_sign")) {
    options.derivative_sign = sign->as_double();
    if (options.derivative_sign != 1.0 && options.derivative_sign != -1.0)
      sign->fail_expected("1 or -1");
  }
  if (auto offset = settings.find("tau_i_offset")) {
    options.tau_i_offset = offset->as_double();
    if (options.tau_i_offset < 0.0)
      offset->fail_expected("a non-negative number");
  }
  return options;
}

std::vector<PidLoopSettings> read_pid_loops(const ConfigNode& loops, const ControllerArgs& args,
                                            const PidOptions& options, PidBoundsRule rule,
                                            std::initializer_list<std::string_view> extra_keys) {
  if (!loops.is_sequence() || loops.size() == 0)
    loops.fail("expected at least one loop");
  std::vector<std::string> allowed{"measured", "input", "bounds"};
  allowed.insert(allowed.end(), extra_keys.begin(), extra_keys.end());
  std::vector<bool> input_used(args.plant.input_count(), false);
  std::vector<PidLoopSettings> result;
  for (std::size_t i = 0; i < loops.size(); ++i) {
    PidLoopSettings settings{PidLoop{}, std::string(), loops.at(i), {}};
    const ConfigNode& loop = settings.node;
    loop.allow_only(allowed);
    const ConfigNode measured = loop["measured"];
    settings.measured = measured.as_string();
    settings.loop.setpoint_index = args.loop.controlled_index(settings.measured, measured);
    settings.loop.state_index = args.loop.controlled_states[settings.loop.setpoint_index];
    const ConfigNode input = loop["input"];
    try {
      settings.loop.input_index = args.plant.input_index(input.as_string());
    } catch (const ConfigError& e) {
      input.fail(e.what());
    }
    if (input_used[settings.loop.input_index]) {
      input.fail(
          fmt::format("input '{}' is already manipulated by another loop", input.as_string()));
    }
    input_used[settings.loop.input_index] = true;

    const auto bounds =
        rule == PidBoundsRule::required ? std::optional(loop["bounds"]) : loop.find("bounds");
    if (bounds)
      bounds->allow_only({"kp", "tau_i", "tau_d"});
    for (std::size_t g = 0; g < kPidGainNames.size(); ++g) {
      const char* gain = kPidGainNames[g];
      if (rule == PidBoundsRule::required || (bounds && bounds->has(gain))) {
        settings.bounds[g] = (*bounds)[gain].as_range();
      } else if (rule == PidBoundsRule::normalised) {
        loop.fail(fmt::format("normalised gains need bounds.{} for this loop", gain));
      } else {
        settings.bounds[g] = kDefaultPidGainBounds[g];
      }
    }
    const double tau_i_low = settings.bounds[1][0];
    if (tau_i_low + options.tau_i_offset <= 0.0) {
      (bounds && bounds->has("tau_i") ? (*bounds)["tau_i"] : loop)
          .fail(fmt::format("tau_i may reach {} but tau_i + tau_i_offset must stay positive "
                            "(tau_i_offset is {})",
                            tau_i_low, options.tau_i_offset));
    }
    result.push_back(std::move(settings));
  }
  return result;
}

InputBounds input_bounds(const Plant& plant) {
  InputBounds bounds;
  for (const auto& u : plant.inputs()) {
    bounds.lower.push_back(u.lower);
    bounds.upper.push_back(u.upper);
  }
  return bounds;
}

}  // namespace gs
