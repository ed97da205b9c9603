// The loop's sensors (SubEpisode::measurements): what a controller is given instead of the state,
// on a plant simple enough to do by hand: two integrators, dx/dt = u and dy/dt = 0, driven by a
// ramp u_k = k + 1, so that x_k = k (k + 1) / 2 before step k.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

#include "allocation_counter.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/error.hpp"
#include "trajectory_values.hpp"

namespace gs {
namespace {

class TwoIntegrators final : public Plant {
 public:
  std::string_view time_unit() const override { return "s"; }
  TwoIntegrators() {
    declare_state({"x", "m", "", 0.0});
    declare_state({"y", "m", "", 0.0});
    declare_input({"u", "m/s", "", -100.0, 100.0, 0.0});
  }
  void derivatives(double, std::span<const double>, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = held.inputs[0];
    dxdt[1] = 0.0;
  }
};

/// Commands u = k + 1 at step k and records what it was shown of x and y.
class RampController final : public Controller {
 public:
  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<RampController>(*this);
  }
  void reset() override {}
  void compute(const Observation& observation, std::span<double> inputs) override {
    shown_x.push_back(observation.measurement()[0]);
    shown_y.push_back(observation.measurement()[1]);
    inputs[0] = static_cast<double>(observation.step() + 1);
  }
  ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double>) override {}

  std::vector<double> shown_x;
  std::vector<double> shown_y;
};

Sensor sensor_of_x(std::size_t delay, std::size_t period) {
  Sensor s;
  s.name = "x";
  s.state = 0;
  s.delay = delay;
  s.period = period;
  return s;
}

class MeasurementsTest : public ::testing::Test {
 protected:
  MeasurementsTest() {
    loop_.dt = 1.0;
    loop_.controlled_names = {"x"};
    loop_.controlled_states = {0};
    loop_.cost.setpoint_error = {0.0};
    loop_.cost.input_change = {0.0};
    loop_.initial_inputs = {0.0};
    loop_.noise.scale = {0.0, 0.0};
    integrator_.method = IntegrationMethod::dopri5;
    integrator_.rtol = integrator_.atol = 1e-12;
    SubEpisode sub;
    sub.steps = 7;
    sub.setpoints = {StepSchedule(0.0)};
    sub.initial_state = {0.0, 2.0};
    scenario_.name = "ramp";
    scenario_.sub_episodes = {sub};
  }

  void declare(std::vector<Sensor> sensors) {
    for (SubEpisode& sub : scenario_.sub_episodes) {
      sub.measurements.declared = true;
      sub.measurements.sensors = sensors;
    }
  }

  Trajectory run(std::uint64_t seed = 0, bool noise = false) {
    auto owned = std::make_unique<RampController>();
    controller_ = owned.get();
    runner_ = std::make_unique<ClosedLoop>(
        plant_, loop_, integrator_, PluginPtr<Controller>(nullptr, std::move(owned), "ramp"));
    Trajectory record(runner_->trajectory_columns(scenario_));
    runner_->run(scenario_, seed, noise, &record);
    return record;
  }

  TwoIntegrators plant_;
  LoopSettings loop_;
  IntegratorSettings integrator_;
  Scenario scenario_;
  RampController* controller_ = nullptr;
  std::unique_ptr<ClosedLoop> runner_;
};

std::vector<double> column(const Trajectory& record, const std::string& name) {
  return gs::testing::column_values(record, name);
}
const auto expect_near = gs::testing::expect_near_values;

TEST_F(MeasurementsTest, WithoutSensorsTheControllerSeesTheStateAndNoColumnIsAdded) {
  const Trajectory record = run();
  expect_near(controller_->shown_x, {0, 1, 3, 6, 10, 15, 21});
  EXPECT_THAT(record.columns(), ::testing::Not(::testing::Contains("x_meas")));
}

TEST_F(MeasurementsTest, AnIdealSensorGivesTheStateAndTheUnmeasuredStateIsNaN) {
  declare({sensor_of_x(0, 1)});
  const Trajectory record = run();
  expect_near(controller_->shown_x, {0, 1, 3, 6, 10, 15, 21});
  for (const double y : controller_->shown_y)
    EXPECT_TRUE(std::isnan(y));
  // The column is what the controller was given at the row's step; the state column is after it.
  expect_near(column(record, "x_meas"), {0, 1, 3, 6, 10, 15, 21});
  expect_near(column(record, "x"), {1, 3, 6, 10, 15, 21, 28});
  EXPECT_THAT(record.columns(), ::testing::Not(::testing::Contains("y_meas")));
}

TEST_F(MeasurementsTest, ADelayShiftsTheMeasurementByExactlyThatManySteps) {
  declare({sensor_of_x(2, 1)});
  const Trajectory record = run();
  // y_k = x_max(0, k - 2).
  expect_near(controller_->shown_x, {0, 0, 0, 1, 3, 6, 10});
  expect_near(column(record, "x_meas"), {0, 0, 0, 1, 3, 6, 10});
}

TEST_F(MeasurementsTest, SamplingHoldsTheLastSample) {
  declare({sensor_of_x(0, 3)});
  run();
  // Samples at steps 0, 3, 6, each held.
  expect_near(controller_->shown_x, {0, 0, 0, 6, 6, 6, 21});
}

TEST_F(MeasurementsTest, SamplingComesBeforeTheDelay) {
  declare({sensor_of_x(1, 2)});
  run();
  // z = x_0, x_0, x_2, x_2, x_4, x_4, x_6 = 0, 0, 3, 3, 10, 10, 21; y_k = z_max(0, k - 1).
  expect_near(controller_->shown_x, {0, 0, 0, 3, 3, 10, 10});
}

TEST_F(MeasurementsTest, EverySubEpisodeStartsItsSensorsAfresh) {
  scenario_.sub_episodes.push_back(scenario_.sub_episodes[0]);
  declare({sensor_of_x(2, 1)});
  const Trajectory record = run();
  ASSERT_EQ(record.rows(), 14u);
  expect_near(column(record, "x_meas"), {0, 0, 0, 1, 3, 6, 10, 0, 0, 0, 1, 3, 6, 10});
}

TEST_F(MeasurementsTest, UniformSensorNoiseStaysInItsBandAndIsSeeded) {
  Sensor s = sensor_of_x(0, 1);
  s.noise = NoiseDistribution::uniform;
  s.scale = 0.25;
  declare({s});
  run(7, true);
  const std::vector<double> noisy = controller_->shown_x;
  const std::vector<double> exact{0, 1, 3, 6, 10, 15, 21};
  for (std::size_t k = 0; k < exact.size(); ++k) {
    EXPECT_LE(std::abs(noisy[k] - exact[k]), 0.25) << k;
    EXPECT_NE(noisy[k], exact[k]) << k;
  }
  run(7, true);
  EXPECT_EQ(controller_->shown_x, noisy);
  run(8, true);
  EXPECT_NE(controller_->shown_x, noisy);
  run(7, false);  // a run without noise measures without it
  expect_near(controller_->shown_x, exact);
}

TEST_F(MeasurementsTest, GaussianSensorNoiseHasItsStandardDeviation) {
  Sensor s = sensor_of_x(0, 1);
  s.noise = NoiseDistribution::gaussian;
  s.scale = 0.5;
  declare({s});
  scenario_.sub_episodes[0].steps = 4000;
  // The ramp ignores what it is shown: a run without noise gives the noise-free values.
  run(3, false);
  const std::vector<double> exact = controller_->shown_x;
  run(3, true);
  const std::vector<double> noisy = controller_->shown_x;
  ASSERT_EQ(noisy.size(), 4000u);
  double sum = 0.0;
  double squares = 0.0;
  for (std::size_t k = 0; k < noisy.size(); ++k) {
    const double e = noisy[k] - exact[k];
    sum += e;
    squares += e * e;
  }
  const double n = static_cast<double>(noisy.size());
  const double mean = sum / n;
  // 4000 draws: the mean within 4 standard errors (0.032) of 0, the deviation within 5 %.
  EXPECT_NEAR(mean, 0.0, 0.032);
  EXPECT_NEAR(std::sqrt(squares / n - mean * mean), 0.5, 0.025);
}

TEST_F(MeasurementsTest, SensorNoiseLeavesTheLoopNoiseStreamAlone) {
  // The loop's noise enters the state; the ramp ignores what it is shown, so the states are the
  // same with or without noisy sensors only if the loop noise draws what it drew before.
  loop_.noise.distribution = NoiseDistribution::uniform;
  loop_.noise.scale = {0.1, 0.1};
  loop_.noise.enters_state = true;
  const Trajectory plain = run(11, true);
  Sensor s = sensor_of_x(1, 1);
  s.noise = NoiseDistribution::gaussian;
  s.scale = 1.0;
  declare({s});
  const Trajectory sensed = run(11, true);
  EXPECT_EQ(column(sensed, "x"), column(plain, "x"));
  EXPECT_EQ(column(sensed, "y"), column(plain, "y"));
}

TEST_F(MeasurementsTest, TheSameSeedMeasuresTheSameOnOneAndTwoThreads) {
  Sensor s = sensor_of_x(1, 2);
  s.noise = NoiseDistribution::gaussian;
  s.scale = 0.3;
  declare({s});
  const std::vector<std::uint64_t> seeds{1, 2, 3, 4};
  const auto measured = [&](ClosedLoop& loop, std::uint64_t seed) {
    Trajectory record(loop.trajectory_columns(scenario_));
    loop.run(scenario_, seed, true, &record);
    return column(record, "x_meas");
  };
  const auto make = [&] {
    return std::make_unique<ClosedLoop>(
        plant_, loop_, integrator_,
        PluginPtr<Controller>(nullptr, std::make_unique<RampController>(), "ramp"));
  };
  std::vector<std::vector<double>> serial(seeds.size()), threaded(seeds.size());
  auto one = make();
  for (std::size_t i = 0; i < seeds.size(); ++i)
    serial[i] = measured(*one, seeds[i]);
  auto a = make();
  auto b = make();
  std::thread first([&] {
    for (std::size_t i = 0; i < seeds.size(); i += 2)
      threaded[i] = measured(*a, seeds[i]);
  });
  std::thread second([&] {
    for (std::size_t i = 1; i < seeds.size(); i += 2)
      threaded[i] = measured(*b, seeds[i]);
  });
  first.join();
  second.join();
  EXPECT_EQ(threaded, serial);
  EXPECT_NE(serial[0], serial[1]);
}

TEST_F(MeasurementsTest, SensorsDoNotAllocatePerStep) {
  Sensor s = sensor_of_x(3, 2);
  s.noise = NoiseDistribution::gaussian;
  s.scale = 0.1;
  declare({s});
  scenario_.sub_episodes[0].steps = 50;
  ClosedLoop loop(plant_, loop_, integrator_,
                  PluginPtr<Controller>(nullptr, std::make_unique<RampController>(), "ramp"));
  loop.begin_sub_episode(scenario_, 0, 1, true);
  for (std::size_t k = 0; k < 5; ++k)  // the ramp's own vectors grow: let them
    loop.act(loop.observe());
  std::size_t allocations = 0;
  {
    const gs::testing::CountAllocations count;
    const Observation observation = loop.observe();
    static_cast<void>(observation);
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace gs
