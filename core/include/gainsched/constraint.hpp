#pragma once
// A limit a plant must respect (issue 25; docs/constraints.md): declared in an experiment's
// `constraints:` section, measured by the loop (gainsched/engine/loop/constraints.hpp) and
// handed to model-based controllers in LoopSettings::constraints, so that an nmpc can plan
// within it. Units are the plant's.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace gs {

/// What a constraint limits.
enum class ConstrainedKind {
  state,   ///< one of the plant's states
  input,   ///< one of the plant's inputs
  output,  ///< a named output (today a controller's signal, Controller::signal_names())
};

/// "state", "input" or "output".
std::string_view to_string(ConstrainedKind kind);

struct Constraint {
  ConstrainedKind kind = ConstrainedKind::state;
  /// Into the plant's states or inputs, or the outputs; the monitor only keeps it for the loop.
  std::size_t index = 0;
  std::string name = {};  ///< of the variable, for messages and summaries
  std::optional<double> min = std::nullopt;
  std::optional<double> max = std::nullopt;
  /// Inputs only: the largest move |u_k - u_{k-1}| per control interval.
  std::optional<double> max_rate = std::nullopt;
  /// Soft constraints are measured like hard ones; what differs is how a controller treats them.
  bool hard = true;

  /// gs::ConfigError, naming the variable and the value, for a non-finite limit, a constraint
  /// without any limit, a max_rate on anything but an input, a negative max_rate, min > max.
  void check() const;

  bool limits_level() const { return min.has_value() || max.has_value(); }
  bool limits_rate() const { return max_rate.has_value(); }

  /// The signed margin of `value` to the level limits: positive inside, negative outside, zero
  /// on a limit. With both limits, the distance to the nearer one: min(value - min, max - value)
  /// (outside, minus the distance to the limit crossed). +inf without level limits.
  double margin(double value) const;
  /// max_rate - |move|, likewise signed; +inf without a rate limit.
  double rate_margin(double move) const;
  /// How far `value` is outside the level limits: max(0, -margin(value)).
  double violation(double value) const;
  /// How far |move| exceeds max_rate: max(0, -rate_margin(move)).
  double rate_violation(double move) const;

  /// "state 'T'", for messages.
  std::string describe() const;
};

}  // namespace gs
