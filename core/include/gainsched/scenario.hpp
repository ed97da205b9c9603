#pragma once
// Scenarios: what a closed loop is run through. A scenario is one or more sub-episodes run one
// after the other, each from a fresh reset; its cost is the sum of theirs.

#include <cstddef>
#include <string>
#include <vector>

#include "gainsched/constraint.hpp"
#include "gainsched/measurement.hpp"
#include "gainsched/parameter_distribution.hpp"
#include "gainsched/schedule.hpp"

namespace gs {

struct SubEpisode {
  std::size_t steps = 0;
  std::vector<StepSchedule> setpoints;     ///< one per controlled variable
  std::vector<StepSchedule> disturbances;  ///< one per plant disturbance
  std::vector<double> initial_state;       ///< one per plant state
  /// The limits in force during this sub-episode (docs/constraints.md): the loop's, with the
  /// scenario's and the sub-episode's own `constraints:` written over them. One per entry of
  /// Scenario::constraints, in its order; a variable only another sub-episode limits has no
  /// limit here (it measures nothing).
  std::vector<Constraint> constraints;
  /// The sensors in force during this sub-episode: the loop's `measurements:` with the
  /// scenario's and the sub-episode's own written over them. Not declared: the loop's
  /// (LoopSettings::measurements).
  Measurements measurements;
  /// The simulated (true) plant's parameters during this sub-episode, one per plant parameter:
  /// the experiment's `plant.parameters` (the nominal model's) with the scenario's and the
  /// sub-episode's own `parameters:` written over them (docs/uncertainty.md). Empty: the loop's
  /// (LoopSettings::parameters). Sampled parameters are drawn over these per rollout.
  std::vector<double> parameters;
};

struct Scenario {
  std::string name;
  std::vector<SubEpisode> sub_episodes;
  /// Every variable some sub-episode limits: the loop's constraints in their order, then those
  /// a scenario or sub-episode adds. Each with the limits of the first sub-episode limiting it:
  /// the names, kinds and indices the loop measures and reports under.
  std::vector<Constraint> constraints;
  /// The parameters drawn afresh for every rollout of this scenario (each rollout's plant),
  /// from a stream of the rollout's seed alone; the same draw holds in all its sub-episodes.
  /// Empty: the plant of every rollout is SubEpisode::parameters.
  std::vector<ParameterDistribution> sampled_parameters;
  std::size_t total_steps() const;
};

}  // namespace gs
