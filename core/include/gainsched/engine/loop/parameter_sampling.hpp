#pragma once
// Drawing a rollout's plant (docs/uncertainty.md): the values of Scenario::sampled_parameters
// come from a stream of the rollout's seed alone, so a rollout draws the same plant on any
// number of threads, in any scenario order and on any MPI rank.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/parameter_distribution.hpp"
#include "gainsched/random.hpp"
#include "gainsched/scenario.hpp"

namespace gs {

/// The stream a rollout's parameters are drawn from: derive_seed(seed, {kParameterStream}).
inline constexpr std::uint64_t kParameterStream = 0x706172616d73ULL;  // "params"

/// The probability the untruncated distribution gives [low, high] (1 for uniform): a truncation
/// keeping almost nothing would make drawing slow, so experiment files are refused below
/// kMinimumTruncationMass.
double truncation_mass(const ParameterDistribution& distribution);
inline constexpr double kMinimumTruncationMass = 0.01;

/// One value of `distribution` from `random`; normal and lognormal redraw until the value is
/// within [low, high] (rejection: the shape inside the interval is the distribution's own).
/// Throws gs::Error if a truncation keeps too little mass to find a value.
double draw_parameter(const ParameterDistribution& distribution, Random& random);

/// The values of a rollout of seed `seed`, one per distribution into `drawn` (same size), in
/// their order. Never allocates.
void draw_parameters(std::span<const ParameterDistribution> distributions, std::uint64_t seed,
                     std::span<double> drawn);

/// The parameters `scenario` varies, in plant order: those it samples and those a sub-episode
/// gives another value than `nominal` (the loop's). The `param_<name>` trajectory columns.
std::vector<std::size_t> varied_parameters(const Scenario& scenario,
                                           std::span<const double> nominal);

/// Each rollout's draws for a summary: {"names": [...], "rollouts": [[one value per name], ...]}
/// (null when `scenario` samples nothing). `rollouts[r]`: EpisodeResult::drawn_parameters.
nlohmann::json drawn_parameters_to_json(const Scenario& scenario,
                                        const std::vector<std::vector<double>>& rollouts);

}  // namespace gs
