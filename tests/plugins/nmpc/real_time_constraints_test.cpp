// nmpc's `mode: real_time` with the experiment's constraints (real_time_iteration.hpp): on the
// linear first_order plant (x' = (K u - x) / tau, K = 2, tau = 0.5, dt = 0.1) one feedback solves
// the constrained QP exactly but for the penalty's rounding, so the pure real-time loop is the
// converged loop with a binding state limit, a rate limit and a soft limit; on the paper's CSTR
// at the high operating point with T <= 385 K it holds the limit at a cost near the converged
// mode's, the same on two threads. And a constraint that never binds: bitwise nothing in real time, Ipopt's tolerance in
// the converged mode (its slacks and move rows are variables and rows of the NLP).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "first_order_nmpc.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

using testing::first_order_nmpc_experiment;
using Rollout = testing::NmpcRollout;

std::string linear_experiment(const std::string& constraints, const std::string& extra = "") {
  return first_order_nmpc_experiment(constraints, R"(scenarios:
  step: {steps: 15, setpoints: {x: 3.0}}
controllers:
  rti: {plugin: nmpc, settings: {horizon: 12, mode: real_time, initial_iterations: 1,
        extra_iterations: 0)" + extra + R"(}}
  converged: {plugin: nmpc, settings: {horizon: 12, tolerance: 1.0e-12)" +
                                                      extra + R"(}}
)");
}

Rollout roll_out(const Experiment& experiment, const std::string& controller,
                 const std::string& scenario) {
  return testing::roll_out_nmpc(experiment, controller, scenario);
}

// Every input of the pure real-time loop against the converged loop's, to `tolerance`.
void expect_converged_loop(const std::string& constraints, const std::string& extra,
                           double tolerance) {
  const auto experiment = Experiment::parse(linear_experiment(constraints, extra), "linear.yaml");
  const Rollout rti = roll_out(*experiment, "rti", "step");
  const Rollout converged = roll_out(*experiment, "converged", "step");
  const std::size_t u = rti.record.column("u");
  for (std::size_t k = 0; k < rti.record.rows(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(rti.record.at(k, u), converged.record.at(k, u), tolerance);
    EXPECT_EQ(rti.record.at(k, rti.record.column("nmpc_iterations")), 1.0);
  }
  EXPECT_NEAR(rti.cost, converged.cost, tolerance * converged.cost);
  EXPECT_EQ(rti.statistics["failures"], 0);
  EXPECT_EQ(rti.statistics["qp_iteration_limit"], 0);
  EXPECT_EQ(converged.statistics["failures"], 0);
}

TEST(NmpcRealTimeConstraints, AHardStateLimitIsTheConvergedLoop) {
  // Unconstrained, x runs to 3; the limit binds from the fourth step on.
  expect_converged_loop("{x: {max: 2.0}}", "", 1e-5);
  const auto experiment = Experiment::parse(linear_experiment("{x: {max: 2.0}}"), "linear.yaml");
  const Rollout rti = roll_out(*experiment, "rti", "step");
  EXPECT_LT(rti.largest("x") - 2.0, 1e-6 * 2.0);
  EXPECT_GT(rti.largest("x"), 2.0 - 1e-3) << "the limit binds";
  EXPECT_EQ(rti.statistics["slack_active_steps"], 0);
  EXPECT_GT(rti.statistics["penalty_rounds"].get<int>(), 0);
}

TEST(NmpcRealTimeConstraints, ARateLimitIsTheConvergedLoop) {
  expect_converged_loop("{u: {max_rate: 0.4}}", "", 1e-6);
}

TEST(NmpcRealTimeConstraints, ASoftLimitAndAnInputLimitAreTheConvergedLoop) {
  expect_converged_loop("{x: {max: 2.0, type: soft}, u: {max: 4.0}}",
                        ", soft_constraint_penalty: 0.5", 1e-5);
}

// From x = 3, past the limit, with u >= 0 the first predictions cannot meet it: a slack, not a
// failure.
TEST(NmpcRealTimeConstraints, AStatePastTheLimitIsASlackNotAFailure) {
  auto text = linear_experiment("{x: {max: 2.0}, u: {min: 0.0}}");
  text.replace(text.find("tau: 0.5}}"), 10, "tau: 0.5}, initial_state: {x: 3.0}}");
  const auto experiment = Experiment::parse(text, "past.yaml");
  const Rollout rti = roll_out(*experiment, "rti", "step");
  EXPECT_EQ(rti.statistics["failures"], 0);
  EXPECT_GE(rti.statistics["slack_active_steps"].get<int>(), 1);
}

TEST(NmpcRealTimeConstraints, RefusesExactStateLimits) {
  auto text = linear_experiment("{x: {max: 2.0}}", ", hard_constraints: exact");
  try {
    Experiment::parse(text, "exact.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("controllers.rti.settings.hard_constraints"));
    EXPECT_THAT(e.what(), HasSubstr("mode: real_time holds state limits with the exact L1 penalty "
                                    "only (its stage-wise QP bounds the inputs); use "
                                    "hard_constraints: penalty or mode: converged"));
  }
}

std::unique_ptr<Experiment> from_file(const std::string& text) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gs_rti_limits_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "experiment.yaml";
  std::ofstream(file) << text;
  auto experiment = Experiment::load(file);
  std::filesystem::remove_all(dir);
  return experiment;
}

// The converged NMPC on this rollout: cost 2.047031347, hottest sample 384.9982 K (docs/mpc.md,
// simulate examples/cstr_paper/constrained.yaml --controller nmpc --scenario test_high_op
// --noise off).
constexpr double kConvergedConstrainedCost = 2.047031347;

std::unique_ptr<Experiment> constrained_cstr() {
  return from_file(std::string("include: \"") + GAINSCHED_SOURCE_DIR +
                   "/examples/cstr_paper/constrained.yaml\"\n" + R"(name: rti
controllers:
  rti: {plugin: nmpc, settings: {horizon: 20, mode: real_time}}
)");
}

TEST(NmpcRealTimeConstraints, TheCstrHoldsTheTemperatureLimitNearTheConvergedCost) {
  const auto experiment = constrained_cstr();
  const Rollout rti = roll_out(*experiment, "rti", "test_high_op");
  EXPECT_EQ(rti.statistics["failures"], 0);
  EXPECT_EQ(rti.statistics["slack_active_steps"], 0);
  EXPECT_LT(rti.largest("T") - 385.0, 1e-6 * 385.0) << rti.largest("T");
  EXPECT_GT(rti.largest("T"), 385.0 - 0.1) << "the limit binds";
  EXPECT_LE(std::abs(rti.cost - kConvergedConstrainedCost), 1e-5 * kConvergedConstrainedCost)
      << rti.cost;
}

TEST(NmpcRealTimeConstraints, ClonesOnTwoThreadsGiveTheSerialTrajectoryBitForBit) {
  const auto experiment = constrained_cstr();
  const Rollout serial = roll_out(*experiment, "rti", "test_high_op");
  Rollout parallel[2];
  std::thread first([&] { parallel[0] = roll_out(*experiment, "rti", "test_high_op"); });
  std::thread second([&] { parallel[1] = roll_out(*experiment, "rti", "test_high_op"); });
  first.join();
  second.join();
  for (const auto& rollout : parallel) {
    EXPECT_EQ(rollout.record.values(), serial.record.values());
    EXPECT_EQ(rollout.cost, serial.cost);
  }
}

// Limits far from anything the loop reaches. Real time: the penalties stay in their zero piece
// and the bounds are the plant's, so the QP is the same, bit for bit. Converged: the slacks and
// the move rows are variables and rows of Ipopt's problem, its barrier terms change its
// iterates, so the solution agrees to the solver's tolerance only.
TEST(NmpcNeverBinds, ALooseConstraintChangesNothing) {
  const std::string loose = "{x: {min: -100, max: 100}, u: {min: -50, max: 50, max_rate: 100}}";
  const auto plain = Experiment::parse(linear_experiment("{}"), "plain.yaml");
  const auto limited = Experiment::parse(linear_experiment(loose), "loose.yaml");
  const Rollout rti_plain = roll_out(*plain, "rti", "step");
  const Rollout rti_loose = roll_out(*limited, "rti", "step");
  EXPECT_EQ(rti_plain.record.values(), rti_loose.record.values());
  EXPECT_EQ(rti_plain.cost, rti_loose.cost);
  EXPECT_EQ(rti_loose.statistics["slack_active_steps"], 0);
  const Rollout converged_plain = roll_out(*plain, "converged", "step");
  const Rollout converged_loose = roll_out(*limited, "converged", "step");
  const std::size_t u = converged_plain.record.column("u");
  for (std::size_t k = 0; k < converged_plain.record.rows(); ++k)
    EXPECT_NEAR(converged_loose.record.at(k, u), converged_plain.record.at(k, u), 1e-7) << k;
  EXPECT_NEAR(converged_loose.cost, converged_plain.cost, 1e-9 * converged_plain.cost);
}

}  // namespace
}  // namespace gs
