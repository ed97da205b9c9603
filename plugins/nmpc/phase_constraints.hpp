#pragma once
// The limits the `nmpc` controller plans within during one sub-episode (docs/mpc.md#constraints).
//
// The loop hands each sub-episode the constraints in force during it (SubEpisode::constraints:
// the loop's, with the scenario's and the sub-episode's own written over them), and the
// controller sees that sub-episode in its first Observation after reset(), which the loop calls
// at every sub-episode's start. A problem's structure (its slacks and move rows) follows the
// list it was made with, so the controller keeps one solver per distinct list it met: made
// when a sub-episode first needs it, reused after. The step loop reads only a pointer.
//
// What the model cannot predict, a limit on an output (a controller's signal), is left out of
// the list and named in the statistics (note_unplanned).

#include <algorithm>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "gainsched/constraint.hpp"

namespace gs::plugins {

/// The entries of `constraints` a plan can hold: states and inputs with at least one limit (a
/// sub-episode lists every variable its scenario limits, those it does not limit without limits).
inline std::vector<Constraint> plannable_constraints(std::span<const Constraint> constraints) {
  std::vector<Constraint> kept;
  for (const Constraint& c : constraints) {
    if (c.kind != ConstrainedKind::output && (c.limits_level() || c.limits_rate()))
      kept.push_back(c);
  }
  return kept;
}

/// Whether two lists make the same problem: the same variables, limits and types, in order.
inline bool same_plan_limits(std::span<const Constraint> a, std::span<const Constraint> b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [](const Constraint& x, const Constraint& y) {
                      return x.kind == y.kind && x.index == y.index && x.min == y.min &&
                             x.max == y.max && x.max_rate == y.max_rate && x.hard == y.hard;
                    });
}

/// Adds to `names` (once each) the limits of `constraints` no plan holds: those on outputs, a
/// controller's signals, which the model does not predict. The loop measures them for the
/// controllers that have the signal; the statistics name them (`unplanned_constraints`).
inline void note_unplanned(std::span<const Constraint> constraints,
                           std::vector<std::string>& names) {
  for (const Constraint& c : constraints) {
    if (c.kind != ConstrainedKind::output || !(c.limits_level() || c.limits_rate()))
      continue;
    std::string name = c.describe();
    if (std::find(names.begin(), names.end(), name) == names.end())
      names.push_back(std::move(name));
  }
}

/// One solver (ShootingSolver or the real-time mode) per distinct list of plannable limits.
/// `make(list)` builds one; the first entry is the loop's (the list the controller was made with).
template <class Solver>
class PhaseSolvers {
 public:
  template <class Make>
  PhaseSolvers(std::vector<Constraint> loop_limits, Make make) {
    add(std::move(loop_limits), make);
  }

  Solver& loop_solver() { return *entries_.front().second; }

  /// The solver for the plannable part of `constraints`, made on first use.
  template <class Make>
  Solver& for_limits(std::span<const Constraint> constraints, Make make) {
    std::vector<Constraint> limits = plannable_constraints(constraints);
    for (auto& [known, solver] : entries_) {
      if (same_plan_limits(known, limits))
        return *solver;
    }
    return add(std::move(limits), make);
  }

  /// Whether any list met so far limits a state or an input.
  bool any_limits() const {
    return std::any_of(entries_.begin(), entries_.end(),
                       [](const auto& entry) { return !entry.first.empty(); });
  }

 private:
  template <class Make>
  Solver& add(std::vector<Constraint> limits, Make make) {
    std::unique_ptr<Solver> solver = make(limits);
    entries_.emplace_back(std::move(limits), std::move(solver));
    return *entries_.back().second;
  }

  std::vector<std::pair<std::vector<Constraint>, std::unique_ptr<Solver>>> entries_;
};

}  // namespace gs::plugins
