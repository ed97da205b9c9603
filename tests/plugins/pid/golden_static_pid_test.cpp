// The static PID of examples/cstr_paper/static_pid.yaml (the paper preset) against the
// reference implementation's noise-free rollouts, step by step.

#include <gtest/gtest.h>

#include <cmath>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "recording_controller.hpp"
#include "reference_data.hpp"

namespace gs {
namespace {

using testing::close_to_reference;
using testing::RecordingController;
using testing::ReferenceTable;

// The reference's 15-value observation.
constexpr const char* kPaperObservation = R"(
history: 3
measurements: {Cb: [0, 1], T: [350, 390], V: [90, 102]}
setpoints: {Cb: [0, 1], V: [99, 101]}
)";

struct Rollout {
  EpisodeResult result;
  Trajectory trajectory;
  std::vector<std::vector<double>> observations;
  std::vector<double> parameters;
};

Rollout run_static_pid(const std::string& scenario_name) {
  const auto experiment =
      Experiment::load(std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/static_pid.yaml");
  const ConfigNode observation_config = ConfigNode::parse(kPaperObservation, "test observation");
  auto recorder = std::make_unique<RecordingController>(
      experiment->create_controller("static_pid"),
      ObservationFeatures(observation_config, experiment->plant(), experiment->control_loop()));
  RecordingController* recording = recorder.get();
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  PluginPtr<Controller>(nullptr, std::move(recorder), "recording"));
  Rollout rollout;
  rollout.trajectory = Trajectory(loop.trajectory_columns());
  rollout.result = loop.run(experiment->scenario(scenario_name), 0, false, &rollout.trajectory);
  rollout.observations = recording->observations;
  rollout.parameters = recording->parameters();
  return rollout;
}

// The reference integrates with LSODA at rtol = atol = 1.49e-8, and its own error is what limits
// agreement: cvode_bdf and dopri5 at 1e-12 agree with each other to 1e-10 on every total, and
// sit 4e-8 (relative) from the reference's totals. Over a 119-step rollout the reference's
// uncontrolled states (Ca, Cc) drift by up to 1.3e-7 absolute, so states are compared at
// relative 1e-6 with an absolute floor of 2e-7, about 13 times the reference's atol.
constexpr double kRelative = 1e-6;
constexpr double kStateFloor = 2e-7;

::testing::AssertionResult state_close(double actual, double expected) {
  return close_to_reference(actual, expected, kRelative, kStateFloor);
}

// A step cost is sum w e^2: a state error de moves it by about 2 sqrt(cost) de.
::testing::AssertionResult cost_close(double actual, double expected) {
  const double floor = 2.0 * std::sqrt(std::abs(expected)) * kStateFloor + 1e-12;
  return close_to_reference(actual, expected, kRelative, floor);
}

// Observations are states normalised as (x - low)/(high - low): compare the states behind them.
::testing::AssertionResult observation_close(double actual, double expected, double low,
                                             double high) {
  return state_close(actual * (high - low) + low, expected * (high - low) + low);
}

void expect_matches_reference(const Rollout& rollout, const ReferenceTable& reference) {
  const Trajectory& t = rollout.trajectory;
  ASSERT_EQ(t.rows(), reference.rows());
  ASSERT_EQ(rollout.observations.size(), reference.rows());
  const std::vector<std::string> states{"Tc", "Fin", "Ca", "Cb", "Cc", "T", "V"};
  const std::vector<std::pair<std::string, std::string>> exact{{"sub_episode", "sub_episode"},
                                                               {"Cb_sp", "Cb_sp"},
                                                               {"V_sp", "V_sp"},
                                                               {"Caf", "Caf"},
                                                               {"kp_Cb", "K0"},
                                                               {"tau_i_Cb", "K1"},
                                                               {"tau_d_Cb", "K2"},
                                                               {"kp_V", "K3"},
                                                               {"tau_i_V", "K4"},
                                                               {"tau_d_V", "K5"}};
  const double low[15] = {0, 350, 90, 0, 350, 90, 0, 350, 90, 0, 99, 0, 99, 0, 99};
  const double high[15] = {1, 390, 102, 1, 390, 102, 1, 390, 102, 1, 101, 1, 101, 1, 101};
  for (std::size_t row = 0; row < t.rows(); ++row) {
    for (const auto& name : states) {
      EXPECT_TRUE(state_close(t.at(row, t.column(name)), reference.at(row, name)))
          << "step " << row << ", " << name;
    }
    for (const auto& [ours, theirs] : exact) {
      EXPECT_TRUE(
          close_to_reference(t.at(row, t.column(ours)), reference.at(row, theirs), 1e-12, 1e-15))
          << "step " << row << ", " << ours;
    }
    EXPECT_TRUE(cost_close(t.at(row, t.column("cost")), reference.at(row, "cost")))
        << "step " << row << ", cost";
    for (std::size_t i = 0; i < 15; ++i) {
      EXPECT_TRUE(observation_close(rollout.observations[row][i],
                                    reference.at(row, fmt::format("obs{}", i)), low[i], high[i]))
          << "step " << row << ", obs" << i;
    }
  }
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_TRUE(close_to_reference(rollout.parameters[i], reference.at(0, fmt::format("a{}", i)),
                                   1e-12, 1e-15))
        << "normalised gain a" << i;
  }
}

TEST(GoldenStaticPid, NormalTestMatchesReferenceStepByStep) {
  const Rollout rollout = run_static_pid("test");
  expect_matches_reference(rollout, ReferenceTable("cirl-cstr/static_pid_normal_test.csv"));
  EXPECT_TRUE(close_to_reference(rollout.result.total_cost, 1.8639925169441969));
}

TEST(GoldenStaticPid, NormalTrainingMatchesReferenceStepByStep) {
  const Rollout rollout = run_static_pid("training");
  expect_matches_reference(rollout, ReferenceTable("cirl-cstr/static_pid_training.csv"));
  ASSERT_EQ(rollout.result.sub_episode_costs.size(), 3u);
  EXPECT_TRUE(close_to_reference(rollout.result.total_cost, 6.208550450523219));
}

}  // namespace
}  // namespace gs
