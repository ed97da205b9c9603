#pragma once
// The evaluation half of a study: every policy on every test scenario, `reps` rollouts each.
// The (policy, scenario) pairs are independent, so they are split over the ranks of the job and
// the threads of each rank; rollout r of every pair sees the same noise (common random numbers),
// and the result is the same whatever the split.

#include <cstddef>
#include <string>
#include <vector>

#include "gainsched/engine/study/study.hpp"

namespace gs::detail {

/// Evaluates `policies` (the same on every rank) as `plan` says, on `threads` threads per rank
/// (0: every core). Collective over the job. On rank 0 of the job, one evaluation per policy and
/// test scenario, policy-major; elsewhere, none. Failed rollouts are logged on rank 0, in order.
std::vector<StudyEvaluation> evaluate_policies(const Experiment& experiment, const StudyPlan& plan,
                                               const std::vector<StudyPolicy>& policies,
                                               std::size_t threads, const StudyLog& log);

}  // namespace gs::detail
