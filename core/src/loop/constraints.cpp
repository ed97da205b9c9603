#include "gainsched/engine/loop/constraints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

void check_finite(const Constraint& constraint, const char* key,
                  const std::optional<double>& limit) {
  if (limit && !std::isfinite(*limit)) {
    throw ConfigError(fmt::format("constraint on {}: {} is {}, not a finite number",
                                  constraint.describe(), key, *limit));
  }
}

}  // namespace

std::string_view to_string(ConstrainedKind kind) {
  switch (kind) {
    case ConstrainedKind::state:
      return "state";
    case ConstrainedKind::input:
      return "input";
    case ConstrainedKind::output:
      return "output";
  }
  return "unknown";
}

std::string Constraint::describe() const {
  return fmt::format("{} '{}'", to_string(kind), name);
}

void Constraint::check() const {
  check_finite(*this, "min", min);
  check_finite(*this, "max", max);
  check_finite(*this, "max_rate", max_rate);
  if (!limits_level() && !limits_rate()) {
    throw ConfigError(fmt::format(
        "constraint on {}: no min, max or max_rate: a constraint needs a limit", describe()));
  }
  if (max_rate && kind != ConstrainedKind::input) {
    throw ConfigError(
        fmt::format("constraint on {}: max_rate {} is only for inputs (the largest move per "
                    "control interval)",
                    describe(), *max_rate));
  }
  if (max_rate && *max_rate < 0.0) {
    throw ConfigError(
        fmt::format("constraint on {}: max_rate {} is negative", describe(), *max_rate));
  }
  if (min && max && *min > *max) {
    throw ConfigError(
        fmt::format("constraint on {}: min {} is greater than max {}", describe(), *min, *max));
  }
}

double Constraint::margin(double value) const {
  double margin = kInfinity;
  if (min)
    margin = value - *min;
  if (max)
    margin = std::min(margin, *max - value);
  return margin;
}

double Constraint::rate_margin(double move) const {
  return max_rate ? *max_rate - std::abs(move) : kInfinity;
}

double Constraint::violation(double value) const {
  return std::max(0.0, -margin(value));
}

double Constraint::rate_violation(double move) const {
  return std::max(0.0, -rate_margin(move));
}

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
