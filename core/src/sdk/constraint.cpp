#include "gainsched/constraint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

}  // namespace gs
