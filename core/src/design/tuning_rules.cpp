#include "gainsched/engine/design/tuning_rules.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/error.hpp"

namespace gs::design {
namespace {

constexpr std::array<TuningRule, 4> kRules{TuningRule::simc_pi, TuningRule::simc_pid,
                                           TuningRule::imc_pi, TuningRule::imc_pid};

/// The ideal form of a series PID Kc (1 + 1/(tau_I s)) (1 + tau_D s).
PidGains from_series(double kc, double tau_i, double tau_d) {
  const double f = 1.0 + tau_d / tau_i;
  return PidGains{kc * f, tau_i * f, tau_d / f};
}

}  // namespace

const char* to_string(TuningRule rule) {
  switch (rule) {
    case TuningRule::simc_pi:
      return "simc-pi";
    case TuningRule::simc_pid:
      return "simc-pid";
    case TuningRule::imc_pi:
      return "imc-pi";
    case TuningRule::imc_pid:
      return "imc-pid";
  }
  return "?";
}

std::vector<std::string> tuning_rule_names() {
  std::vector<std::string> names;
  for (const TuningRule rule : kRules)
    names.emplace_back(to_string(rule));
  return names;
}

TuningRule parse_tuning_rule(std::string_view name) {
  for (const TuningRule rule : kRules) {
    if (name == to_string(rule))
      return rule;
  }
  auto names = tuning_rule_names();
  const std::string last = names.back();
  names.pop_back();
  throw ConfigError(fmt::format("unknown tuning rule '{}': expected {} or {}", name,
                                fmt::join(names, ", "), last));
}

bool has_derivative(TuningRule rule) {
  return rule == TuningRule::simc_pid || rule == TuningRule::imc_pid;
}

PidGains tune(const ProcessModel& model, double theta, TuningRule rule,
              std::optional<double> tau_c) {
  if (model.kind == ResponseKind::none || model.gain == 0.0 || !std::isfinite(model.gain)) {
    throw ConfigError(
        "the loop's input does not move its controlled variable at this operating point (zero "
        "gain): no rule can tune it");
  }
  const double closed_loop = tau_c.value_or(theta);
  const double sum = closed_loop + theta;
  if (!(sum > 0.0) || closed_loop < 0.0) {
    throw ConfigError(fmt::format(
        "tau_c = {:g} with a dead time of {:g}: tau_c + theta must be positive (a model "
        "without dead time needs tau_c > 0)",
        closed_loop, theta));
  }
  const double k = model.gain;
  if (model.kind == ResponseKind::integrating) {
    if (rule == TuningRule::simc_pi || rule == TuningRule::simc_pid)
      return PidGains{1.0 / (k * sum), 4.0 * sum, 0.0};
    const double lambda = closed_loop;
    return PidGains{(2.0 * lambda + theta) / (k * sum * sum), 2.0 * lambda + theta, 0.0};
  }
  const double tau = model.time_constant;
  switch (rule) {
    case TuningRule::simc_pi:
      return PidGains{tau / (k * sum), std::min(tau, 4.0 * sum), 0.0};
    case TuningRule::simc_pid: {
      const double lead = tau + theta / 3.0;
      return from_series(lead / (k * sum), std::min(lead, 4.0 * sum), theta / 3.0);
    }
    case TuningRule::imc_pi:
      return PidGains{tau / (k * sum), tau, 0.0};
    case TuningRule::imc_pid:
      return PidGains{(2.0 * tau + theta) / (k * (2.0 * closed_loop + theta)), tau + theta / 2.0,
                      tau * theta / (2.0 * tau + theta)};
  }
  return {};
}

}  // namespace gs::design
