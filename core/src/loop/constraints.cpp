#include "gainsched/engine/loop/constraints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {

void ViolationMetrics::add(double time, double dt, double violation) {
  if (!(violation > 0.0))
    return;
  ++steps_violated;
  largest_violation = std::max(largest_violation, violation);
  integrated_violation += violation * dt;
  if (!first_violation_time)
    first_violation_time = time;
}

nlohmann::json to_json(const ViolationMetrics& metrics) {
  return {{"steps_violated", metrics.steps_violated},
          {"largest_violation", metrics.largest_violation},
          {"integrated_violation", metrics.integrated_violation},
          {"first_violation_time", metrics.first_violation_time
                                       ? nlohmann::json(*metrics.first_violation_time)
                                       : nlohmann::json(nullptr)}};
}

nlohmann::json to_json(const Constraint& constraint, const ViolationSummary& summary) {
  nlohmann::json json = {{"variable", constraint.name},
                         {"kind", to_string(constraint.kind)},
                         {"hard", constraint.hard}};
  if (constraint.min)
    json["min"] = *constraint.min;
  if (constraint.max)
    json["max"] = *constraint.max;
  if (constraint.max_rate)
    json["max_rate"] = *constraint.max_rate;
  if (constraint.limits_level())
    json["level"] = to_json(summary.level);
  if (constraint.limits_rate())
    json["rate"] = to_json(summary.rate);
  return json;
}

ConstraintMonitor::ConstraintMonitor(std::vector<Constraint> constraints)
    : constraints_(std::move(constraints)), summaries_(constraints_.size()) {
  for (const Constraint& constraint : constraints_) {
    constraint.check();
    needs_moves_ = needs_moves_ || constraint.limits_rate();
  }
}

void ConstraintMonitor::reset() {
  std::fill(summaries_.begin(), summaries_.end(), ViolationSummary{});
}

void ConstraintMonitor::observe(double time, double dt, std::span<const double> values,
                                std::span<const double> moves) {
  const std::size_t count = constraints_.size();
  if (values.size() != count) {
    throw Error(
        fmt::format("constraint monitor: {} values for {} constraints", values.size(), count));
  }
  if (needs_moves_ && moves.size() != count) {
    throw Error(fmt::format("constraint monitor: {} moves for {} constraints, some with a max_rate",
                            moves.size(), count));
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw Error(
        fmt::format("constraint monitor: the control interval {} at time {} is not "
                    "positive and finite",
                    dt, time));
  }
  for (std::size_t i = 0; i < count; ++i) {
    const Constraint& constraint = constraints_[i];
    ViolationSummary& summary = summaries_[i];
    if (constraint.limits_level()) {
      if (!std::isfinite(values[i])) {
        throw Error(fmt::format("constraint on {}: the value at time {} is {}, not a finite number",
                                constraint.describe(), time, values[i]));
      }
      summary.level.add(time, dt, constraint.violation(values[i]));
    }
    if (constraint.limits_rate()) {
      if (!std::isfinite(moves[i])) {
        throw Error(fmt::format("constraint on {}: the move at time {} is {}, not a finite number",
                                constraint.describe(), time, moves[i]));
      }
      summary.rate.add(time, dt, constraint.rate_violation(moves[i]));
    }
  }
}

}  // namespace gs
