#pragma once
// What a rollout's constraint violations add to its cost in training (issue 25;
// docs/constraints.md, "Training"), so that an optimizer can be taught to respect the limits
// the loop measures.
//
// Per rollout, over every limit of every constraint of its scenario (level and rate, hard and
// soft), with I the limit's integrated violation (sum_k v_k dt, ViolationMetrics):
//   linear     weight * I      an exact penalty: above some weight, a policy that can stay
//                              within the limits gains nothing by crossing them;
//   quadratic  weight * I^2    gentle near the limit, steep far from it;
// plus failure_cost, once, when the rollout violated a hard limit at all (any step, level or
// rate). The integrated violation is the metric the summaries report, so what training is
// penalised for is what `run` shows.

#include <cstddef>
#include <optional>
#include <span>

#include "gainsched/config.hpp"
#include "gainsched/constraint.hpp"
#include "gainsched/engine/loop/constraints.hpp"

namespace gs {

/// `training.constraint_penalty`.
struct ConstraintPenalty {
  enum class Form { linear, quadratic };
  double weight = 0.0;  ///< cost units per (variable unit x time unit), or its square
  Form form = Form::linear;
  double failure_cost = 0.0;  ///< added once to a rollout that violated a hard limit
};

/// Reads `constraint_penalty: {weight, form, failure_cost}`; ConfigError (file:line:col) for a
/// weight or failure_cost that is negative or not finite, an unknown form or key, or a section
/// that sets neither a weight nor a failure cost.
ConstraintPenalty parse_constraint_penalty(const ConfigNode& node);

/// "linear" or "quadratic".
const char* to_string(ConstraintPenalty::Form form);

/// Whether a rollout violated any limit, and any hard one, of `constraints`, measured as
/// `summaries` (one per constraint, ClosedLoop::violations()).
struct RolloutViolations {
  bool any = false;
  bool hard = false;
};
RolloutViolations rollout_violations(std::span<const Constraint> constraints,
                                     std::span<const ViolationSummary> summaries);

/// The penalty of one rollout (header comment); 0 without violations.
double constraint_penalty(const ConstraintPenalty& penalty, std::span<const Constraint> constraints,
                          std::span<const ViolationSummary> summaries);

}  // namespace gs
