// The optimal bound's starts (OptimalBoundSettings::steady_state_starts) on a non-convex problem:
// the Van de Vusse study's 400-step `test` scenario (examples/van_de_vusse/nmpc_comparison.yaml,
// cB held by FV alone, QK at -1113.5 kJ/h), whose steady-state map has a maximum in FV at
// 14.7434 1/h. From the constant guess Ipopt stops at a local optimum on the rising branch that
// the NMPC without a target, on the falling branch, beats (4.512151289, docs/mpc.md); from the
// falling branch's steady states it finds the bound below it.

#include <gtest/gtest.h>

#include <string>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"

namespace gs {
namespace {

constexpr double kFoldDilution = 14.7434;
constexpr double kNmpcWithoutTarget = 4.512151289;

OptimalBound van_de_vusse_bound(bool steady_state_starts) {
  const auto experiment = Experiment::load(std::string(GAINSCHED_SOURCE_DIR) +
                                           "/examples/van_de_vusse/nmpc_comparison.yaml");
  OptimalBoundSettings settings;
  settings.held_inputs = {{experiment->plant().input_index("QK"), -1113.5}};
  settings.steady_state_starts = steady_state_starts;
  return optimal_bound(*experiment, experiment->scenario("test"), settings);
}

TEST(OptimalBoundStarts, TheVanDeVusseBoundIsBelowTheNmpcWithoutTarget) {
  const OptimalBound bound = van_de_vusse_bound(true);
  ASSERT_EQ(bound.starts.size(), 1u);
  EXPECT_EQ(bound.starts[0], "steady state 1 of 1");
  EXPECT_EQ(bound.start_count[0], 2u);
  EXPECT_NEAR(bound.cost.total_cost, 1.149475684, 1e-6);
  EXPECT_LE(bound.cost.total_cost, kNmpcWithoutTarget);
  // On the falling branch: every move above the maximum but one, the last before the jump to
  // 1.08 (a dip of FV to 5.05 that makes cB rise at once: the non-minimum-phase response).
  const auto& inputs = bound.inputs.sub_episodes[0];
  std::size_t below = 0;
  for (std::size_t k = 0; k < inputs.size() / 2; ++k)
    below += inputs[2 * k] < kFoldDilution ? 1 : 0;
  EXPECT_EQ(below, 1u);
  EXPECT_LT(inputs[2 * 299], kFoldDilution);
}

TEST(OptimalBoundStarts, FromTheConstantGuessAloneItIsALocalOptimum) {
  const OptimalBound bound = van_de_vusse_bound(false);
  EXPECT_EQ(bound.starts[0], "constant");
  EXPECT_EQ(bound.start_count[0], 1u);
  EXPECT_NEAR(bound.cost.total_cost, 37.9160556, 1e-5);
  EXPECT_GT(bound.cost.total_cost, kNmpcWithoutTarget);
}

}  // namespace
}  // namespace gs
