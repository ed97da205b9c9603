// CIRL (examples/cstr_paper/cirl_disturbance.yaml) and pure RL (pure_rl_disturbance.yaml) with
// the reference's policies against the reference implementation's noise-free rollouts, step by
// step, on the paper preset's disturbance test.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/network.hpp"
#include "recording_controller.hpp"
#include "reference_data.hpp"

namespace gs {
namespace {

using testing::close_to_reference;
using testing::RecordingController;
using testing::ReferenceTable;

// The reference's 15-value observation (what the paper preset gives cirl and mlp).
constexpr const char* kPaperObservation = R"(
history: 3
measurements: {Cb: [0, 1], T: [350, 390], V: [90, 102]}
setpoints: {Cb: [0, 1], V: [99, 101]}
)";
const double kObservationLow[15] = {0, 350, 90, 0, 350, 90, 0, 350, 90, 0, 99, 0, 99, 0, 99};
const double kObservationHigh[15] = {1, 390, 102, 1, 390, 102, 1, 390, 102, 1, 101, 1, 101, 1, 101};

struct Rollout {
  EpisodeResult result;
  Trajectory trajectory;
  std::vector<std::vector<double>> observations;
};

Rollout run(const std::string& example, const std::string& controller) {
  const auto experiment =
      Experiment::load(std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/" + example);
  const ConfigNode observation_config = ConfigNode::parse(kPaperObservation, "test observation");
  auto recorder = std::make_unique<RecordingController>(
      experiment->create_controller(controller),
      ObservationFeatures(observation_config, experiment->plant(), experiment->control_loop()));
  RecordingController* recording = recorder.get();
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  PluginPtr<Controller>(nullptr, std::move(recorder), "recording"));
  Rollout rollout;
  rollout.trajectory = Trajectory(loop.trajectory_columns());
  rollout.result =
      loop.run(experiment->scenario("test_disturbance"), 0, false, &rollout.trajectory);
  rollout.observations = recording->observations;
  return rollout;
}

// As golden_static_pid_test.cpp: the reference's LSODA (rtol = atol = 1.49e-8) limits agreement,
// so states and inputs are compared at relative 1e-6 with an absolute floor of 2e-7.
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

::testing::AssertionResult observation_close(double actual, double expected, std::size_t i) {
  const double span = kObservationHigh[i] - kObservationLow[i];
  return state_close(actual * span + kObservationLow[i], expected * span + kObservationLow[i]);
}

// The actions are the policy evaluated on observations that carry the state's error: the
// networks' input-output gain (at most about 10 for these policies, with Cb entering at scale 1)
// turns a 2e-7 state error into up to about 2e-6 in a, and the gain bounds' half-width (15 for
// Kp of Cb) into 3e-5 in K. Measured: a within 6e-8, K within 4e-7 of the reference. The network
// itself is checked exactly (1e-12) on the reference's own observations below.
constexpr double kActionFloor = 2e-6;

struct Expected {
  const char* file;
  std::size_t actions;
  bool gains;
};

void expect_matches_reference(const Rollout& rollout, const ReferenceTable& reference,
                              const Expected& expected) {
  const Trajectory& t = rollout.trajectory;
  ASSERT_EQ(t.rows(), reference.rows());
  ASSERT_EQ(rollout.observations.size(), reference.rows());
  const std::vector<std::string> states{"Tc", "Fin", "Ca", "Cb", "Cc", "T", "V"};
  const std::vector<std::string> exact{"sub_episode", "Cb_sp", "V_sp", "Caf"};
  const std::vector<std::pair<std::string, std::string>> gains{
      {"kp_Cb", "K0"}, {"tau_i_Cb", "K1"}, {"tau_d_Cb", "K2"},
      {"kp_V", "K3"},  {"tau_i_V", "K4"},  {"tau_d_V", "K5"}};
  const double gain_half_width[6] = {15.0, 10.0, 4.995, 0.5, 1.0, 0.495};
  for (std::size_t row = 0; row < t.rows(); ++row) {
    for (const auto& name : states) {
      EXPECT_TRUE(state_close(t.at(row, t.column(name)), reference.at(row, name)))
          << "step " << row << ", " << name;
    }
    for (const auto& name : exact) {
      EXPECT_TRUE(
          close_to_reference(t.at(row, t.column(name)), reference.at(row, name), 1e-12, 1e-15))
          << "step " << row << ", " << name;
    }
    EXPECT_TRUE(cost_close(t.at(row, t.column("cost")), reference.at(row, "cost")))
        << "step " << row << ", cost";
    for (std::size_t i = 0; i < 15; ++i) {
      EXPECT_TRUE(observation_close(rollout.observations[row][i],
                                    reference.at(row, fmt::format("obs{}", i)), i))
          << "step " << row << ", obs" << i;
    }
    for (std::size_t i = 0; i < expected.actions; ++i) {
      const std::string name = fmt::format("a{}", i);
      EXPECT_TRUE(close_to_reference(t.at(row, t.column(name)), reference.at(row, name), kRelative,
                                     kActionFloor))
          << "step " << row << ", " << name;
    }
    if (!expected.gains)
      continue;
    for (std::size_t i = 0; i < gains.size(); ++i) {
      EXPECT_TRUE(close_to_reference(t.at(row, t.column(gains[i].first)),
                                     reference.at(row, gains[i].second), kRelative,
                                     gain_half_width[i] * kActionFloor))
          << "step " << row << ", " << gains[i].first;
    }
  }
}

// The network alone, on the reference's own observations: exact up to summation order.
void expect_network_matches(const std::string& policy, std::size_t width, const Expected& expected,
                            const ReferenceTable& reference) {
  std::ifstream in(std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/policies/" + policy);
  ASSERT_TRUE(in) << policy;
  NetworkShape shape;
  shape.hidden = {width, width};
  Mlp mlp(15, shape, expected.actions);
  mlp.load_json(nlohmann::json::parse(in));
  std::vector<double> obs(15);
  std::vector<double> actions(expected.actions);
  for (std::size_t row = 0; row < reference.rows(); ++row) {
    for (std::size_t i = 0; i < 15; ++i)
      obs[i] = reference.at(row, fmt::format("obs{}", i));
    mlp.forward(obs, actions);
    for (std::size_t i = 0; i < expected.actions; ++i) {
      EXPECT_TRUE(
          close_to_reference(actions[i], reference.at(row, fmt::format("a{}", i)), 1e-12, 1e-14))
          << "step " << row << ", a" << i;
    }
  }
}

TEST(GoldenCirl, DisturbanceTestMatchesReferenceStepByStep) {
  const Expected expected{"cirl-cstr/cirl_dist_test.csv", 6, true};
  const ReferenceTable reference(expected.file);
  const Rollout rollout = run("cirl_disturbance.yaml", "cirl_dist");
  expect_matches_reference(rollout, reference, expected);
  EXPECT_TRUE(close_to_reference(rollout.result.total_cost, 1.3777378406366696));
  std::printf("CIRL disturbance test total: %.16g (reference 1.3777378406366696)\n",
              rollout.result.total_cost);
}

TEST(GoldenCirl, NetworkMatchesReferenceActions) {
  const Expected expected{"cirl-cstr/cirl_dist_test.csv", 6, true};
  expect_network_matches("cirl_dist0.json", 16, expected, ReferenceTable(expected.file));
}

TEST(GoldenPureRl, DisturbanceTestMatchesReferenceStepByStep) {
  const Expected expected{"cirl-cstr/rl_dist_test.csv", 2, false};
  const ReferenceTable reference(expected.file);
  const Rollout rollout = run("pure_rl_disturbance.yaml", "rl_dist");
  expect_matches_reference(rollout, reference, expected);
  EXPECT_TRUE(close_to_reference(rollout.result.total_cost, 1.7624895680646364));
  std::printf("pure RL disturbance test total: %.16g (reference 1.7624895680646364)\n",
              rollout.result.total_cost);
}

TEST(GoldenPureRl, NetworkMatchesReferenceActions) {
  const Expected expected{"cirl-cstr/rl_dist_test.csv", 2, false};
  expect_network_matches("rl_dist.json", 128, expected, ReferenceTable(expected.file));
}

}  // namespace
}  // namespace gs
