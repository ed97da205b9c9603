#include "gainsched/engine/training/constraint_penalty.hpp"

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {

namespace {

double non_negative(const ConfigNode& node, const char* what) {
  const double value = node.as_double();
  // A negative weight or cost would reward crossing a limit.
  if (value < 0.0)
    node.fail(fmt::format("expected a non-negative {}, found {}", what, value));
  return value;
}

double penalty_of(const ConstraintPenalty& penalty, const ViolationMetrics& metrics) {
  const double integrated = metrics.integrated_violation;
  return penalty.form == ConstraintPenalty::Form::linear ? penalty.weight * integrated
                                                         : penalty.weight * integrated * integrated;
}

bool violated(const ViolationSummary& summary) {
  return summary.level.steps_violated > 0 || summary.rate.steps_violated > 0;
}

void check_sizes(std::span<const Constraint> constraints,
                 std::span<const ViolationSummary> summaries) {
  if (constraints.size() != summaries.size()) {
    throw Error(fmt::format("constraint penalty: {} constraints but {} violation summaries",
                            constraints.size(), summaries.size()));
  }
}

}  // namespace

ConstraintPenalty parse_constraint_penalty(const ConfigNode& node) {
  node.allow_only({"weight", "form", "failure_cost"});
  ConstraintPenalty penalty;
  const auto weight = node.find("weight");
  const auto failure = node.find("failure_cost");
  if (!weight && !failure) {
    node.fail(
        "expected a weight (the cost of the integrated violation) or a failure_cost (the cost "
        "of a rollout that violated a hard limit), or both");
  }
  if (weight)
    penalty.weight = non_negative(*weight, "weight");
  if (failure)
    penalty.failure_cost = non_negative(*failure, "cost");
  if (const auto form = node.find("form")) {
    penalty.form = form->as_choice({"linear", "quadratic"}) == "linear"
                       ? ConstraintPenalty::Form::linear
                       : ConstraintPenalty::Form::quadratic;
  }
  return penalty;
}

const char* to_string(ConstraintPenalty::Form form) {
  return form == ConstraintPenalty::Form::linear ? "linear" : "quadratic";
}

RolloutViolations rollout_violations(std::span<const Constraint> constraints,
                                     std::span<const ViolationSummary> summaries) {
  check_sizes(constraints, summaries);
  RolloutViolations result;
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    if (!violated(summaries[i]))
      continue;
    result.any = true;
    result.hard = result.hard || constraints[i].hard;
  }
  return result;
}

double constraint_penalty(const ConstraintPenalty& penalty, std::span<const Constraint> constraints,
                          std::span<const ViolationSummary> summaries) {
  check_sizes(constraints, summaries);
  double sum = 0.0;
  for (const ViolationSummary& summary : summaries)
    sum += penalty_of(penalty, summary.level) + penalty_of(penalty, summary.rate);
  if (rollout_violations(constraints, summaries).hard)
    sum += penalty.failure_cost;
  return sum;
}

}  // namespace gs
