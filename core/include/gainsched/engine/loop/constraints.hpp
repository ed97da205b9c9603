#pragma once
// Limits a plant must respect, and how far a rollout broke them (issue 25; docs/constraints.md).
//
// The loop samples at control instants, so violations are measured there: the sample of step k,
// taken at t_k, stands for the whole control interval [t_k, t_k + dt), as the loop's cost does.
// Per limit of a constraint, with v_k >= 0 the violation at step k (in the variable's units):
//   steps_violated        the number of steps with v_k > 0 (a value on the limit is inside);
//   largest_violation     max_k v_k (0 when none);
//   integrated_violation  sum_k v_k dt, magnitude x time in the plant's units and time unit;
//   first_violation_time  t_k of the first step with v_k > 0 (none when there is none).
// The level limits (min, max) and the rate limit (max_rate) are measured apart: a move per
// control interval and a level are not the same quantity, and a controller may break one only.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/constraint.hpp"

namespace gs {

/// The four metrics of one limit over the steps observed (header comment).
struct ViolationMetrics {
  std::size_t steps_violated = 0;
  double largest_violation = 0.0;
  double integrated_violation = 0.0;
  std::optional<double> first_violation_time = std::nullopt;

  /// Accounts for step k's violation `violation` (>= 0) sampled at `time`, held over `dt`.
  void add(double time, double dt, double violation);
  bool operator==(const ViolationMetrics&) const = default;
};

/// A constraint's metrics: its level limits' and its rate limit's (each all zero when the
/// constraint has no such limit).
struct ViolationSummary {
  ViolationMetrics level;
  ViolationMetrics rate;
  bool operator==(const ViolationSummary&) const = default;
};

/// {"steps_violated", "largest_violation", "integrated_violation", "first_violation_time"},
/// the time null when there was no violation.
nlohmann::json to_json(const ViolationMetrics& metrics);
/// The metrics of several rollouts of one constraint combined, per metric, as the summaries
/// report them: the median and the worst (the most steps, the largest violations, the earliest
/// first violation; a rollout without a violation has no first time, and the median of the
/// times is null when at most half the rollouts had one).
nlohmann::json to_json_over_rollouts(const std::vector<ViolationMetrics>& rollouts);

/// Per constraint of `constraints`: {"variable", "kind", "hard", the limits given, "rollouts",
/// "rollouts_violated" (with any violation, level or rate), "level" and/or "rate" as
/// to_json_over_rollouts}; `rollouts[r][i]` is rollout r's summary of constraint i.
nlohmann::json violations_to_json(const std::vector<Constraint>& constraints,
                                  const std::vector<std::vector<ViolationSummary>>& rollouts);

/// {"variable", "kind", "hard", the limits given ("min", "max", "max_rate"), "level" (with a
/// min or max) and "rate" (with a max_rate), each as to_json(ViolationMetrics)}.
nlohmann::json to_json(const Constraint& constraint, const ViolationSummary& summary);

/// Measures a rollout's violations of a list of constraints, step by step. Sized once:
/// observe() neither allocates nor throws, unless it refuses its arguments.
class ConstraintMonitor {
 public:
  ConstraintMonitor() = default;
  /// check()s every constraint (gs::ConfigError).
  explicit ConstraintMonitor(std::vector<Constraint> constraints);

  const std::vector<Constraint>& constraints() const { return constraints_; }
  /// Whether observe() needs moves: some constraint has a max_rate.
  bool needs_moves() const { return needs_moves_; }

  /// Forgets every step observed, for the next rollout.
  void reset();

  /// Puts `limits` (one per constraint, same variables in the same order: a sub-episode's
  /// SubEpisode::constraints) in force for the steps observed next, without allocating. A
  /// constraint without any limit there measures nothing until limits are put in force again.
  /// gs::Error for a wrong size.
  void use_limits(std::span<const Constraint> limits);

  /// Step k, at `time`, held over `dt` (> 0). values[i], read only for a constraint with a min
  /// or max, is constraint i's variable at `time`: the state x_k the loop charges step k for,
  /// or for an input what the loop measures (the applied input, or the controller's request
  /// where the loop enforces the limit).
  /// moves[i], read only for a constraint with a max_rate, is the move measured against it: the
  /// controller's request u_k minus the input u_{k-1} applied before, so that a request beyond
  /// max_rate is a violation even when the loop applies only max_rate. `moves` may be empty
  /// when no constraint has a max_rate. gs::Error for wrong sizes, a dt that is not positive
  /// and finite, and a non-finite value or move.
  void observe(double time, double dt, std::span<const double> values,
               std::span<const double> moves = {});

  /// One per constraint, in the constraints' order.
  const std::vector<ViolationSummary>& summaries() const { return summaries_; }

 private:
  std::vector<Constraint> constraints_;
  std::vector<ViolationSummary> summaries_;
  bool needs_moves_ = false;
};

}  // namespace gs
