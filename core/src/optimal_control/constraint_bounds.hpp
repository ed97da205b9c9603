#pragma once
// What the two transcriptions of a declared constraint share (ShootingTranscription's Ipopt
// problem and RealTimeIteration's stage-wise QP, docs/mpc.md#constraints): the check of its
// variable's index and an input's level limits as tighter input bounds.

#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>

#include <fmt/format.h>

#include "gainsched/constraint.hpp"
#include "gainsched/error.hpp"

namespace gs::detail {

/// ConfigError when a state or input constraint's index is not below the model's count.
inline void check_constraint_index(const Constraint& c, std::size_t states, std::size_t inputs) {
  const std::size_t count = c.kind == ConstrainedKind::state ? states : inputs;
  if (c.kind != ConstrainedKind::output && c.index >= count) {
    throw ConfigError(fmt::format("the constraint on {} has index {}, not below {}", c.describe(),
                                  c.index, count));
  }
}

/// An input is the controller's own: its level limits tighten the bounds of every move row
/// (`lower`, `upper`: rows of `inputs` entries) and are met exactly. ConfigError when no value
/// is left.
inline void tighten_input_bounds(const Constraint& c, std::size_t inputs, std::span<double> lower,
                                 std::span<double> upper) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (std::size_t at = c.index; at < lower.size(); at += inputs) {
    lower[at] = std::max(lower[at], c.min.value_or(-inf));
    upper[at] = std::min(upper[at], c.max.value_or(inf));
    if (lower[at] > upper[at]) {
      throw ConfigError(fmt::format(
          "the limits of {} leave no value within the plant's input bounds", c.describe()));
    }
  }
}

}  // namespace gs::detail
