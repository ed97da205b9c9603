#pragma once
// How a controller's test reward spreads over the plants a sampled scenario draws
// (docs/uncertainty.md): over every draw, seed and rollout, the median, the 10th percentile and
// the worst, and the shares of rollouts that failed or violated a limit. A mean hides the one
// plant on which a controller falls apart; the lower tail is what robustness is about.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/engine/study/study.hpp"

namespace gs::detail {

/// The q-quantile (0 <= q <= 1) of `sorted` (ascending) by linear interpolation between order
/// statistics (Hyndman and Fan's type 7, numpy's and R's default): sorted[h] + (h - floor(h)) x
/// (sorted[floor(h) + 1] - sorted[floor(h)]) with h = (n - 1) q. NaN of none.
double quantile_of_sorted(std::span<const double> sorted, double q);

struct Robustness {
  std::size_t rollouts = 0;  ///< every rollout tried: draws x seeds
  std::size_t failed = 0;    ///< rollouts whose integration failed (no reward)
  std::size_t violated = 0;  ///< rollouts that ended but violated a limit of the scenario
  double median = 0.0;       ///< of the rewards of the rollouts that ended (NaN if none)
  double p10 = 0.0;          ///< their 10th percentile (quantile_of_sorted)
  double worst = 0.0;        ///< their minimum
  double failed_share() const;
  double violated_share() const;
};

/// The statistics of every rollout of every seed of `controller` on `scenario` in `evaluations`.
/// A rollout violated a limit when any of its ViolationSummary entries has a step violated.
Robustness robustness_of(const std::vector<StudyEvaluation>& evaluations,
                         const std::string& controller, const std::string& scenario);

nlohmann::json to_json(const Robustness& r);

/// A controller's gap to the optimal bound over the plants of a sampled scenario, rollout by
/// rollout: the bound's reward of the plant the rollout drew minus the rollout's reward.
struct DrawnBoundGap {
  std::size_t rollouts = 0;  ///< rollouts that ended on a plant whose bound was solved
  double median = 0.0;       ///< NaN if none
  double worst = 0.0;        ///< the largest gap
};

/// The gaps of every rollout of every seed of `controller` on `scenario`; `bound_rewards[rep]`
/// the bound of the plant rollout `rep` drew (optimal_bound_rewards_per_draw), NaN: not solved.
DrawnBoundGap drawn_bound_gap(const std::vector<StudyEvaluation>& evaluations,
                              const std::string& controller, const std::string& scenario,
                              const std::vector<double>& bound_rewards);

nlohmann::json to_json(const DrawnBoundGap& gap);

/// The plan's test scenarios that draw their plant (Scenario::sampled_parameters), in its
/// order: the only ones with robustness statistics, so other studies' outputs are unchanged.
std::vector<std::string> sampled_test_scenarios(const Experiment& experiment,
                                                const StudyPlan& plan);

/// summary.md's robustness table: a row per controller and sampled scenario, in the plan's
/// order; `sampled` the plan's test scenarios that draw their plant.
std::string robustness_table(const StudyPlan& plan, const std::vector<std::string>& sampled,
                             const nlohmann::json& robustness);

/// The costs (minus the rewards) of every rollout that ended of every controller on `scenario`,
/// one CSV row each: controller,index,seed,cost (index: the controller's position in the plan,
/// from 1, the box's x), what the box plot draws.
std::string cost_samples_csv(const StudyPlan& plan, const std::vector<StudyEvaluation>& evaluations,
                             const std::string& scenario);

}  // namespace gs::detail
