// The nmpc controller's `mode: real_time` (plugins/nmpc/real_time_mode.hpp): on the linear
// first_order plant one Gauss-Newton step per interval is the converged solution, so the closed
// loop is the converged mode's, with and without active input bounds; on the paper's CSTR the
// test cost is within 0.5 % of the converged NMPC's; clones on two threads give the serial
// trajectory bit for bit; the settings only the other mode reads are refused.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <thread>

#include "first_order_nmpc.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

std::string linear_experiment(const std::string& real_time, const std::string& converged,
                              double setpoint, std::size_t steps) {
  return testing::first_order_nmpc_experiment("", R"(scenarios:
  step: {steps: )" + std::to_string(steps) + ", setpoints: {x: " +
                                                      std::to_string(setpoint) + R"(}}
controllers:
  rti: {plugin: nmpc, settings: )" + real_time +
                                                      R"(}
  converged: {plugin: nmpc, settings: )" + converged + R"(}
)");
}

struct Rollout {
  Trajectory record;
  nlohmann::json statistics;
  double cost = 0.0;
};

Rollout roll_out(const Experiment& experiment, const std::string& controller,
                 const std::string& scenario) {
  ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(),
                  experiment.create_controller(controller));
  Rollout rollout{Trajectory(loop.trajectory_columns()), {}, 0.0};
  rollout.cost = loop.run(experiment.scenario(scenario), 0, false, &rollout.record).total_cost;
  rollout.statistics = loop.controller().statistics();
  return rollout;
}

// Every step's input of the real-time loop against the converged loop's: one step from the
// shifted plan (and from the constant plan at the first step, initial_iterations: 1) is exact,
// so pure RTI (extra_iterations: 0) is the converged loop.
void expect_same_loop(double setpoint, bool bounds_active) {
  const auto experiment = Experiment::parse(
      linear_experiment(
          "{horizon: 12, mode: real_time, initial_iterations: 1, extra_iterations: 0}",
          "{horizon: 12, tolerance: 1.0e-12}", setpoint, 15),
      "linear.yaml");
  const Rollout rti = roll_out(*experiment, "rti", "step");
  const Rollout converged = roll_out(*experiment, "converged", "step");
  const std::size_t u = rti.record.column("u");
  std::size_t at_bound = 0;
  for (std::size_t k = 0; k < rti.record.rows(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(rti.record.at(k, u), converged.record.at(k, u), 1e-6);
    EXPECT_EQ(rti.record.at(k, rti.record.column("nmpc_iterations")), 1.0);
    if (std::abs(rti.record.at(k, u)) > 10.0 - 1e-9)
      ++at_bound;
  }
  EXPECT_EQ(at_bound > 0, bounds_active);
  EXPECT_EQ(rti.statistics["failures"], 0);
  EXPECT_EQ(rti.statistics["iterations"], 15);
  EXPECT_EQ(converged.statistics["failures"], 0);
}

TEST(NmpcRealTimeLinear, EveryStepIsTheConvergedSolutionWithoutActiveBounds) {
  expect_same_loop(1.5, false);
}

TEST(NmpcRealTimeLinear, EveryStepIsTheConvergedSolutionWithActiveInputBounds) {
  expect_same_loop(12.0, true);
}

// The converged NMPC's cost on this rollout, 1.305715022 (docs/mpc.md#converged-or-real-time:
// examples/cstr_paper/setpoint_tracking.yaml's nmpc with mode: converged, test, noise off).
constexpr double kConvergedCstrCost = 1.305715022;

const char* const kCstrExperiment = R"(
name: rti
preset: paper
controllers:
  rti: {plugin: nmpc, settings: {horizon: 20, mode: rti}}
)";

TEST(NmpcRealTimeCstr, TheTestCostIsWithinHalfAPercentOfTheConvergedNmpc) {
  const auto experiment = Experiment::parse(kCstrExperiment, "rti.yaml");
  const Rollout rti = roll_out(*experiment, "rti", "test");
  EXPECT_EQ(rti.statistics["failures"], 0);
  EXPECT_EQ(rti.statistics["preparation_failures"], 0);
  EXPECT_LE(std::abs(rti.cost - kConvergedCstrCost), 0.005 * kConvergedCstrCost) << rti.cost;
}

TEST(NmpcRealTimeDeterminism, ClonesOnTwoThreadsGiveTheSerialTrajectoryBitForBit) {
  const auto experiment = Experiment::parse(kCstrExperiment, "rti.yaml");
  const Rollout serial = roll_out(*experiment, "rti", "test");
  Rollout parallel[2];
  std::thread first([&] { parallel[0] = roll_out(*experiment, "rti", "test"); });
  std::thread second([&] { parallel[1] = roll_out(*experiment, "rti", "test"); });
  first.join();
  second.join();
  for (const auto& rollout : parallel) {
    EXPECT_EQ(rollout.record.values(), serial.record.values());
    EXPECT_EQ(rollout.cost, serial.cost);
  }
}

void expect_refused(const std::string& settings, const std::string& key,
                    const std::string& message) {
  try {
    Experiment::parse(linear_experiment(settings, "{}", 1.0, 5), "bad.yaml");
    FAIL() << "accepted " << settings;
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("controllers.rti.settings." + key));
    EXPECT_THAT(e.what(), HasSubstr(message));
  }
}

TEST(NmpcRealTimeSettings, RefusesWhatTheRealTimeIterationDoesNotDo) {
  expect_refused("{mode: fast}", "mode", "expected converged, real_time or rti, got 'fast'");
  expect_refused("{mode: rti, horizon: 5, control_horizon: 2}", "control_horizon",
                 "control horizon equal to the horizon");
  expect_refused("{mode: rti, state_bounds: true}", "state_bounds", "no state bounds yet");
  expect_refused("{mode: rti, hessian: exact}", "hessian", "Ipopt's (mode: converged)");
  expect_refused("{initial_iterations: 3}", "initial_iterations", "a setting of mode: real_time");
  expect_refused("{mode: rti, step_threshold: 0}", "step_threshold",
                 "expected a fraction of the input range > 0, got 0");
  expect_refused("{mode: rti, initial_iterations: 0}", "initial_iterations",
                 "expected 1 to 1000 iterations, got 0");
}

}  // namespace
}  // namespace gs
