#include "gainsched/engine/loop/constraints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "median.hpp"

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

namespace {

nlohmann::json limits_json(const Constraint& constraint) {
  nlohmann::json json = {{"variable", constraint.name},
                         {"kind", to_string(constraint.kind)},
                         {"hard", constraint.hard}};
  if (constraint.min)
    json["min"] = *constraint.min;
  if (constraint.max)
    json["max"] = *constraint.max;
  if (constraint.max_rate)
    json["max_rate"] = *constraint.max_rate;
  return json;
}

}  // namespace

nlohmann::json to_json_over_rollouts(const std::vector<ViolationMetrics>& rollouts) {
  if (rollouts.empty())
    throw Error("violation metrics over no rollouts");
  std::vector<double> steps, largest, integrated, first;
  for (const ViolationMetrics& m : rollouts) {
    steps.push_back(static_cast<double>(m.steps_violated));
    largest.push_back(m.largest_violation);
    integrated.push_back(m.integrated_violation);
    first.push_back(m.first_violation_time.value_or(std::numeric_limits<double>::infinity()));
  }
  const auto worst = [](const std::vector<double>& v) {
    return *std::max_element(v.begin(), v.end());
  };
  const auto time = [](double t) {
    return std::isfinite(t) ? nlohmann::json(t) : nlohmann::json(nullptr);
  };
  return {
      {"steps_violated", {{"median", detail::median_of(steps)}, {"worst", worst(steps)}}},
      {"largest_violation", {{"median", detail::median_of(largest)}, {"worst", worst(largest)}}},
      {"integrated_violation",
       {{"median", detail::median_of(integrated)}, {"worst", worst(integrated)}}},
      {"first_violation_time",
       {{"median", time(detail::median_of(first))},
        {"worst", time(*std::min_element(first.begin(), first.end()))}}}};
}

nlohmann::json violations_to_json(const std::vector<Constraint>& constraints,
                                  const std::vector<std::vector<ViolationSummary>>& rollouts) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const Constraint& constraint = constraints[i];
    nlohmann::json json = limits_json(constraint);
    std::vector<ViolationMetrics> level, rate;
    std::size_t violated = 0;
    for (const auto& rollout : rollouts) {
      if (rollout.size() != constraints.size()) {
        throw Error(fmt::format("a rollout has {} violation summaries for {} constraints",
                                rollout.size(), constraints.size()));
      }
      level.push_back(rollout[i].level);
      rate.push_back(rollout[i].rate);
      if (rollout[i].level.steps_violated > 0 || rollout[i].rate.steps_violated > 0)
        ++violated;
    }
    json["rollouts"] = rollouts.size();
    json["rollouts_violated"] = violated;
    if (!rollouts.empty()) {
      if (constraint.limits_level())
        json["level"] = to_json_over_rollouts(level);
      if (constraint.limits_rate())
        json["rate"] = to_json_over_rollouts(rate);
    }
    out.push_back(std::move(json));
  }
  return out;
}

nlohmann::json to_json(const Constraint& constraint, const ViolationSummary& summary) {
  nlohmann::json json = limits_json(constraint);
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

void ConstraintMonitor::use_limits(std::span<const Constraint> limits) {
  if (limits.size() != constraints_.size()) {
    throw Error(fmt::format("constraint monitor: {} limits for {} constraints", limits.size(),
                            constraints_.size()));
  }
  bool needs_moves = false;
  for (std::size_t i = 0; i < limits.size(); ++i) {
    Constraint& constraint = constraints_[i];
    constraint.min = limits[i].min;
    constraint.max = limits[i].max;
    constraint.max_rate = limits[i].max_rate;
    constraint.hard = limits[i].hard;
    needs_moves = needs_moves || constraint.limits_rate();
  }
  needs_moves_ = needs_moves;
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
