// nmpc plans within the constraints in force during each sub-episode (SubEpisode::constraints:
// the loop's with the scenario's and the sub-episode's own written over them), in both modes;
// limits on outputs, which the model does not predict, are named in its statistics. On the
// first_order plant (x' = (K u - x) / tau, K = 2, tau = 0.5, dt = 0.1), noise off: a setpoint of
// 3 runs x past 2 unless a limit holds it.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "first_order_nmpc.hpp"
#include "gainsched/engine/experiment/experiment.hpp"

namespace gs {
namespace {

constexpr double kTight = 2.0;

struct Rollout : testing::NmpcRollout {
  /// The largest x of each sub-episode.
  std::vector<double> largest_x;
};

Rollout roll_out(const std::string& loop_constraints, const std::string& scenario,
                 const std::string& settings = "{horizon: 10}") {
  const auto e = Experiment::parse(
      testing::first_order_nmpc_experiment(
          loop_constraints, "scenarios:\n  phases: " + scenario +
                                "\ncontrollers:\n  mpc: {plugin: nmpc, settings: " + settings +
                                "}\n"),
      "phases.yaml");
  Rollout r{testing::roll_out_nmpc(*e, "mpc", "phases"), {}};
  const std::size_t sub = r.record.column("sub_episode");
  const std::size_t x = r.record.column("x");
  for (std::size_t k = 0; k < r.record.rows(); ++k) {
    const auto index = static_cast<std::size_t>(r.record.at(k, sub));
    if (r.largest_x.size() <= index)
      r.largest_x.resize(index + 1, -1e300);
    r.largest_x[index] = std::max(r.largest_x[index], r.record.at(k, x));
  }
  return r;
}

const std::string kPhases =
    "{setpoints: {x: 3.0}, sub_episodes: [{steps: 12}, {steps: 12, constraints: {x: {max: 2.0}}},"
    " {steps: 12}]}";
const std::string kFree =
    "{setpoints: {x: 3.0}, sub_episodes: [{steps: 12}, {steps: 12}, {steps: 12}]}";

// The tighter limit of the middle phase holds there only: the first phase is bitwise the
// unconstrained loop's, the last runs past the limit again.
void expect_held_in_the_middle_phase_only(const std::string& settings, double tolerance) {
  const Rollout free = roll_out("{}", kFree, settings);
  const Rollout phased = roll_out("{}", kPhases, settings);
  ASSERT_EQ(phased.largest_x.size(), 3u);
  EXPECT_GT(free.largest_x[1], 1.01 * kTight) << "unconstrained, the limit would be crossed";
  EXPECT_GT(phased.largest_x[0], 1.01 * kTight);
  EXPECT_LT(phased.largest_x[1] - kTight, tolerance * kTight);
  EXPECT_GT(phased.largest_x[1], kTight - 1e-3) << "the limit binds";
  EXPECT_GT(phased.largest_x[2], 1.01 * kTight) << "and is lifted after its phase";
  // Twelve steps of the first phase: the same as without any limit.
  for (std::size_t k = 0; k < 12; ++k) {
    for (std::size_t c = 0; c < free.record.columns().size(); ++c)
      EXPECT_EQ(phased.record.at(k, c), free.record.at(k, c)) << k << " " << c;
  }
  EXPECT_GE(phased.cost, free.cost);
  EXPECT_EQ(phased.statistics["failures"], 0);
  EXPECT_EQ(phased.statistics["slack_active_steps"], 0);
  EXPECT_FALSE(free.statistics.contains("slack_active_steps"));
}

TEST(NmpcPhaseConstraints, ASubEpisodesTighterLimitHoldsInThatPhaseOnly) {
  expect_held_in_the_middle_phase_only("{horizon: 10}", 1e-6);
}

TEST(NmpcPhaseConstraints, InRealTimeModeTooTheLimitHoldsInItsPhaseOnly) {
  expect_held_in_the_middle_phase_only("{horizon: 10, mode: real_time}", 1e-6);
}

// A scenario's own limit, over the loop's looser one, holds in every phase.
TEST(NmpcPhaseConstraints, AScenariosLimitOverTheLoopsHolds) {
  const Rollout loose = roll_out("{x: {max: 2.8}}", "{steps: 20, setpoints: {x: 3.0}}");
  const Rollout tight =
      roll_out("{x: {max: 2.8}}", "{steps: 20, setpoints: {x: 3.0}, constraints: {x: {max: 2.0}}}");
  ASSERT_EQ(loose.largest_x.size(), 1u);
  EXPECT_LT(loose.largest_x[0] - 2.8, 1e-6 * 2.8);
  EXPECT_GT(loose.largest_x[0], 2.8 - 1e-3);
  EXPECT_LT(tight.largest_x[0] - kTight, 1e-6 * kTight);
  EXPECT_GT(tight.largest_x[0], kTight - 1e-3);
}

// A limit on an output (here the nmpc's own signal nmpc_iterations, which the loop measures) is
// no part of any plan: the statistics name it, and the plan is the unconstrained one.
TEST(NmpcPhaseConstraints, AnOutputLimitIsNamedAsUnplanned) {
  const Rollout free = roll_out("{}", "{steps: 8, setpoints: {x: 3.0}}");
  const Rollout output =
      roll_out("{nmpc_iterations: {max: 100}}", "{steps: 8, setpoints: {x: 3.0}}");
  EXPECT_EQ(output.statistics["unplanned_constraints"], "output 'nmpc_iterations'");
  EXPECT_FALSE(free.statistics.contains("unplanned_constraints"));
  EXPECT_EQ(output.cost, free.cost);
}

}  // namespace
}  // namespace gs
