#pragma once
// What the tracking plots draw of a scenario's constraints (docs/constraints.md): each level
// limit of a plotted variable as a line over the sub-episodes it is in force in, and the
// stretches where a rollout violated it, on the plots' time axis (the sub-episodes laid end to
// end, row index x dt, as plots.cpp's band files).

#include <cstddef>
#include <span>
#include <vector>

#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/scenario.hpp"

namespace gs::detail {

/// One side (min or max) of a level limit over one sub-episode: [t_start, t_end) at `value`.
struct LimitSegment {
  double t_start = 0.0;
  double t_end = 0.0;
  double value = 0.0;
  friend bool operator==(const LimitSegment&, const LimitSegment&) = default;
};

/// A run of consecutive violated control intervals within one sub-episode: [t_start, t_end).
struct ViolatedStretch {
  double t_start = 0.0;
  double t_end = 0.0;
  friend bool operator==(const ViolatedStretch&, const ViolatedStretch&) = default;
};

/// The level limits of scenario.constraints[constraint] in every sub-episode that has them, in
/// sub-episode order, min before max. None for a variable without level limits.
std::vector<LimitSegment> limit_segments(const Scenario& scenario, std::size_t constraint,
                                         double dt);

/// The control intervals whose sample the loop measured outside the level limits of
/// scenario.constraints[constraint] (a state or an input) in any of `runs` (trajectories of
/// `scenario`), merged into stretches: the steps steps_violated counts, each standing for
/// [t_k, t_k + dt). A state's sample at step k is x_k: the sub-episode's initial state at k = 0,
/// the row of step k - 1 after. None for an output.
std::vector<ViolatedStretch> violated_stretches(const Scenario& scenario, std::size_t constraint,
                                                std::span<const Trajectory* const> runs, double dt);

}  // namespace gs::detail
