// loop.input_delay: a dead time of N control steps between the controller and the plant, on a
// plant simple enough to do by hand: two integrators, dx/dt = u and dy/dt = w.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/error.hpp"
#include "trajectory_values.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

class TwoIntegrators final : public Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  TwoIntegrators() {
    declare_state({"x", "m", "", 0.0});
    declare_state({"y", "m", "", 0.0});
    declare_input({"u", "m/s", "", -10.0, 10.0, 0.0});
    declare_input({"w", "m/s", "", -10.0, 10.0, 0.0});
  }
  void derivatives(double, std::span<const double>, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = held.inputs[0];
    dxdt[1] = held.inputs[1];
  }
};

/// Commands u = w = k + 1 at step k (a ramp, so every step's input is distinct) and records the
/// u_{k-1} it was shown.
class RampController final : public Controller {
 public:
  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<RampController>(*this);
  }
  void reset() override {}
  void compute(const Observation& observation, std::span<double> inputs) override {
    shown_previous.push_back(observation.previous_inputs()[0]);
    inputs[0] = inputs[1] = static_cast<double>(observation.step() + 1);
  }
  ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double>) override {}

  std::vector<double> shown_previous;
};

class InputDelayTest : public ::testing::Test {
 protected:
  InputDelayTest() {
    loop_.dt = 1.0;
    loop_.controlled_names = {"x"};
    loop_.controlled_states = {0};
    loop_.cost.setpoint_error = {0.0};
    loop_.cost.input_change = {1.0, 0.0};
    loop_.initial_inputs = {0.5, -0.5};
    loop_.noise.scale = {0.0, 0.0};
    integrator_.method = IntegrationMethod::dopri5;
    integrator_.rtol = integrator_.atol = 1e-12;
    SubEpisode sub;
    sub.steps = 6;
    sub.setpoints = {StepSchedule(0.0)};
    sub.initial_state = {0.0, 0.0};
    scenario_.name = "ramp";
    scenario_.sub_episodes = {sub, sub};
  }

  /// Runs the scenario; returns the recorded trajectory.
  Trajectory run(double* total_cost = nullptr) {
    auto owned = std::make_unique<RampController>();
    controller_ = owned.get();
    runner_ = std::make_unique<ClosedLoop>(
        plant_, loop_, integrator_, PluginPtr<Controller>(nullptr, std::move(owned), "ramp"));
    Trajectory record(runner_->trajectory_columns());
    const EpisodeResult result = runner_->run(scenario_, 0, false, &record);
    if (total_cost)
      *total_cost = result.total_cost;
    return record;
  }

  TwoIntegrators plant_;
  LoopSettings loop_;
  IntegratorSettings integrator_;
  Scenario scenario_;
  RampController* controller_ = nullptr;
  std::unique_ptr<ClosedLoop> runner_;
};

// x after step k is the sum of what the plant was given over steps 0..k, each for dt = 1.
const auto column = gs::testing::column_values;
const auto expect_near = gs::testing::expect_near_values;

TEST_F(InputDelayTest, WithoutADelayThePlantGetsTheCommandedInput) {
  const Trajectory record = run();
  // u_k = k + 1: x = 1, 3, 6, 10, 15, 21.
  expect_near(column(record, "x", 0, 6), {1, 3, 6, 10, 15, 21});
}

TEST_F(InputDelayTest, TheResponseStartsExactlyNStepsLater) {
  loop_.input_delay = {3, 1};
  const Trajectory record = run();
  // The plant gets u_-1 = 0.5 over steps 0..2, then u_0 = 1, u_1 = 2, u_2 = 3.
  expect_near(column(record, "x", 0, 6), {0.5, 1.0, 1.5, 2.5, 4.5, 7.5});
  // w is one step late: -0.5 at step 0, then 1, 2, 3, 4, 5.
  expect_near(column(record, "y", 0, 6), {-0.5, 0.5, 2.5, 5.5, 9.5, 14.5});
  // The trajectory records the commanded inputs, not the delayed ones.
  expect_near(column(record, "u", 0, 6), {1, 2, 3, 4, 5, 6});
}

TEST_F(InputDelayTest, ControllerAndCostSeeTheCommandedInputs) {
  double undelayed = 0.0;
  run(&undelayed);
  const std::vector<double> shown = controller_->shown_previous;
  loop_.input_delay = {4, 0};
  double delayed = 0.0;
  run(&delayed);
  // Input-change cost per sub-episode: (1 - 0.5)^2 + 5 * 1^2 = 5.25, the same with a delay.
  EXPECT_NEAR(undelayed, 2 * 5.25, 1e-12);
  EXPECT_NEAR(delayed, 2 * 5.25, 1e-12);
  EXPECT_EQ(controller_->shown_previous, shown);
  EXPECT_EQ(shown[0], 0.5);
  EXPECT_EQ(shown[1], 1.0);
}

TEST_F(InputDelayTest, EverySubEpisodeStartsFromTheInitialInputs) {
  loop_.input_delay = {2, 2};
  const Trajectory record = run();
  ASSERT_EQ(record.rows(), 12u);
  // The second sub-episode does not see the first one's last inputs.
  expect_near(column(record, "x", 6, 6), column(record, "x", 0, 6));
  expect_near(column(record, "x", 0, 3), {0.5, 1.0, 2.0});
}

TEST_F(InputDelayTest, AllZeroDelaysChangeNothing) {
  const Trajectory plain = run();
  loop_.input_delay = {0, 0};
  const Trajectory zero = run();
  ASSERT_EQ(zero.rows(), plain.rows());
  for (std::size_t row = 0; row < plain.rows(); ++row) {
    EXPECT_EQ(zero.at(row, zero.column("x")), plain.at(row, plain.column("x")));
    EXPECT_EQ(zero.at(row, zero.column("y")), plain.at(row, plain.column("y")));
  }
}

TEST_F(InputDelayTest, AWrongNumberOfDelaysIsRefused) {
  loop_.input_delay = {1};
  try {
    run();
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("loop.input_delay has 1 values for the plant's 2 inputs"));
  }
}

// The experiment file: `loop.input_delay` on the first_order plant plugin.
std::string experiment(const std::string& delay) {
  return R"(
plant: {plugin: first_order}
integrator: {method: dp45, rtol: 1.0e-10, atol: 1.0e-10}
loop:
  dt: 0.1
  controlled: [x]
)" + delay +
         R"(
scenarios:
  step: {steps: 20, setpoints: {x: 1}}
controllers:
  pid:
    plugin: pid
    settings:
      loops: [{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0}]
)";
}

std::string error_of(const std::string& yaml) {
  try {
    Experiment::parse(yaml, "delay.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << yaml;
  return "";
}

TEST(InputDelayFile, IsReadPerInput) {
  const auto with = Experiment::parse(experiment("  input_delay: {u: 7}"), "delay.yaml");
  EXPECT_EQ(with->loop().input_delay, std::vector<std::size_t>{7});
  const auto without = Experiment::parse(experiment(""), "delay.yaml");
  EXPECT_TRUE(without->loop().input_delay.empty());
}

TEST(InputDelayFile, BadValuesAreRefusedWithTheirLocation) {
  EXPECT_THAT(error_of(experiment("  input_delay: {v: 2}")),
              HasSubstr("delay.yaml:7:20: loop.input_delay.v: the plant has no input named 'v'"));
  EXPECT_THAT(error_of(experiment("  input_delay: {u: -1}")),
              HasSubstr("delay.yaml:7:20: loop.input_delay.u:"));
  EXPECT_THAT(error_of(experiment("  input_delay: {u: 1.5}")),
              HasSubstr("delay.yaml:7:20: loop.input_delay.u:"));
  EXPECT_THAT(error_of(experiment("  input_delay: {u: 100001}")),
              HasSubstr("expected a delay of at most 100000 steps, found 100001"));
  EXPECT_THAT(error_of(experiment("  input_delay: [2]")),
              HasSubstr("delay.yaml:7:16: loop.input_delay: expected a mapping from input names to "
                        "delays in steps"));
}

}  // namespace
}  // namespace gs
