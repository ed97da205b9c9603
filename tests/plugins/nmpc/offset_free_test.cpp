// Offset-free NMPC (plugins/nmpc/estimated_model.hpp, docs/mpc.md#offset-free-nmpc): on the
// first_order plant, a step of the unmeasured load disturbance d leaves plain NMPC (its model
// holds d at 0) with a steady-state offset; the NMPC given the estimate of the `ekf` augmented
// with d removes it, in both modes, and an output bias estimate makes the measurement track the
// setpoint. The loop here is written out (measure, estimate, control, advance) so that the
// estimate is exactly the EKF's after its update with this step's measurement; clones on two
// threads repeat the serial rollout bit for bit.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/estimator.hpp"
#include "gainsched/history.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/observation.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs {
namespace {

constexpr double kSetpoint = 1.0;
constexpr double kLoad = 0.5;         // d from step kStep on
constexpr std::size_t kStep = 10;     // the step at which d steps
constexpr std::size_t kSteps = 80;    // rollout length
constexpr std::size_t kSettled = 70;  // from here on the offset-free loops are within 1e-6

const char* const kExperiment = R"(
plant: {plugin: first_order}
integrator: {method: dopri5, rtol: 1.0e-10, atol: 1.0e-10}
loop:
  dt: 0.1
  controlled: [x]
  cost: {setpoint_error: {x: 1.0}, input_change: {u: 0.01}}
scenarios:
  step: {steps: 10, setpoints: {x: 1.0}}
controllers:
  converged: {plugin: nmpc, settings: {horizon: 10}}
  rti: {plugin: nmpc, settings: {horizon: 10, mode: rti}}
  target: {plugin: nmpc, settings: {horizon: 10, terminal_cost: lqr}}
)";

struct Rollout {
  std::vector<double> x;         ///< true state after each step
  std::vector<double> measured;  ///< y = x + bias at each step
  nlohmann::json statistics;
};

class OffsetFreeNmpc : public ::testing::Test {
 protected:
  OffsetFreeNmpc() : experiment_(Experiment::parse(kExperiment, "offset_free.yaml")) {}

  // `ekf_yaml` empty: plain NMPC (no estimate). `bias`: a constant sensor offset on x.
  PluginPtr<Estimator> make_ekf(const std::string& ekf_yaml) {
    settings_.emplace(ConfigNode::parse(ekf_yaml, "ekf.yaml"));
    return loader_.create_estimator(
        "ekf", EstimatorArgs{*settings_, experiment_->plant(), experiment_->control_loop(),
                             measured_, &experiment_->loop(), &experiment_->integrator()});
  }

  Rollout run(Controller& controller, Estimator* ekf, double bias = 0.0) const {
    const Plant& plant = experiment_->plant();
    const double dt = experiment_->control_loop().dt;
    const auto truth = make_integrator(plant, experiment_->integrator());
    std::vector<double> x{0.0}, y{0.0}, u{0.0}, previous{0.0}, d{0.0};
    const std::vector<double> p = plant.default_parameters();
    const std::vector<double> r{kSetpoint};
    History measurements(1, 1), setpoints(1, 1);
    measurements.fill(x);
    setpoints.fill(r);
    controller.reset();
    if (ekf != nullptr)
      ekf->reset(x, 7);
    Rollout rollout;
    for (std::size_t k = 0; k < kSteps; ++k) {
      y[0] = x[0] + bias;
      if (ekf != nullptr) {
        if (k > 0)
          ekf->predict(static_cast<double>(k - 1) * dt, previous);
        ekf->update(y);
      }
      measurements.push(y);
      Observation observation(measurements, setpoints, r, previous, k, static_cast<double>(k) * dt,
                              dt);
      if (ekf != nullptr)
        observation.set_estimate(ekf->estimate(), ekf->variable_names());
      controller.compute(observation, u);
      if (k == kStep)
        d[0] = kLoad;
      truth->advance(PlantInputs{u, d, p}, static_cast<double>(k) * dt, dt, x);
      previous = u;
      rollout.x.push_back(x[0]);
      rollout.measured.push_back(x[0] + bias);
    }
    rollout.statistics = controller.statistics();
    return rollout;
  }

  // The largest |x - r| from step kSettled on.
  static double settled_offset(const std::vector<double>& values) {
    double worst = 0.0;
    for (std::size_t k = kSettled; k < values.size(); ++k)
      worst = std::max(worst, std::abs(values[k] - kSetpoint));
    return worst;
  }

  // The last step whose |x - r| is 1e-6 or more.
  static std::size_t last_outside(const std::vector<double>& values) {
    std::size_t last = 0;
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (std::abs(values[k] - kSetpoint) >= 1e-6)
        last = k;
    }
    return last;
  }

  std::unique_ptr<Experiment> experiment_;
  PluginLoader loader_;
  MeasurementModel measured_{{0}, {0.0}};
  std::optional<ConfigNode> settings_;
};

const char* const kAugmented =
    "augment: [d]\nprocess_noise: {x: 1.0e-4, d: 1.0e-2}\nmeasurement_noise: {x: 1.0e-3}\n";

TEST_F(OffsetFreeNmpc, PlainNmpcLeavesAnOffsetThatTheEstimatedDisturbanceRemoves) {
  for (const std::string name : {"converged", "rti"}) {
    SCOPED_TRACE(name);
    const auto plain = experiment_->create_controller(name);
    const Rollout without = run(*plain, nullptr);
    // The model's d = 0: at a steady state the plan from x = r + e predicts x falling towards
    // K u, and the input that makes the predicted cost stationary leaves the plant at
    // K (u + d) = r + e. e = 0.112300037 in both modes (they solve the same problem).
    EXPECT_NEAR(without.x.back() - kSetpoint, 0.1123000371, 1e-9);
    EXPECT_NEAR(without.x[kSettled] - kSetpoint, 0.1123000371, 1e-9);
    const auto controller = experiment_->create_controller(name);
    const auto ekf = make_ekf(kAugmented);
    const Rollout with = run(*controller, ekf.get());
    EXPECT_LT(settled_offset(with.x), 1e-6);
    // 15 intervals after the step (measured: the last step off by 1e-6 or more is 24 converged,
    // 25 real-time).
    EXPECT_LE(last_outside(with.x), kStep + 15);
    EXPECT_EQ(with.statistics["from_estimate"], "state, d (disturbance)");
  }
}

// With the steady-state target and terminal cost, the target is solved again with every new
// estimate of d (its target input r / K - d): the loop is offset-free too.
TEST_F(OffsetFreeNmpc, TheSteadyStateTargetIsComputedWithTheEstimatedDisturbance) {
  const auto plain = experiment_->create_controller("target");
  const Rollout without = run(*plain, nullptr);
  EXPECT_GT(without.x.back() - kSetpoint, 0.01);
  // One target: the setpoint never changes.
  EXPECT_EQ(without.statistics["targets"], 1);
  const auto controller = experiment_->create_controller("target");
  const auto ekf = make_ekf(kAugmented);
  const Rollout with = run(*controller, ekf.get());
  EXPECT_LT(settled_offset(with.x), 1e-6);
  EXPECT_GT(with.statistics["targets"].get<std::size_t>(), 10u);
  EXPECT_EQ(with.statistics["target_unreachable"], 0);
}

// The output-disturbance model: the load step shows as a bias of the measured x, the plan tracks
// r - b, and the measurement (here the true x: the sensor has no bias) settles at r.
TEST_F(OffsetFreeNmpc, AnEstimatedOutputBiasMakesTheMeasurementTrackTheSetpoint) {
  for (const std::string name : {"converged", "rti"}) {
    SCOPED_TRACE(name);
    const auto controller = experiment_->create_controller(name);
    const auto ekf = make_ekf(
        "output_disturbances: [x]\nprocess_noise: {x: 1.0e-4, x_bias: 1.0e-2}\n"
        "measurement_noise: {x: 1.0e-3}\n");
    const Rollout with = run(*controller, ekf.get());
    EXPECT_LT(settled_offset(with.measured), 1e-6);
    // Slower than the augmented d: the step shows in the bias only through the filter's
    // dynamics (measured: the last step off by 1e-6 or more is 68 in both modes).
    EXPECT_GE(last_outside(with.measured), kStep);
    EXPECT_LE(last_outside(with.measured), kStep + 60);
    EXPECT_EQ(with.statistics["from_estimate"], "state, x_bias (output bias)");
  }
}

// A biased sensor (y = x + 0.3 from the start): the measurement settles at r, the plant at r - 0.3.
TEST_F(OffsetFreeNmpc, ASensorBiasIsTrackedOutOfTheMeasurement) {
  const auto controller = experiment_->create_controller("rti");
  const auto ekf = make_ekf(
      "output_disturbances: [x]\nprocess_noise: {x: 1.0e-4, x_bias: 1.0e-2}\n"
      "measurement_noise: {x: 1.0e-3}\n");
  const Rollout with = run(*controller, ekf.get(), 0.3);
  EXPECT_LT(settled_offset(with.measured), 1e-6);
  EXPECT_NEAR(with.x.back(), kSetpoint - 0.3, 1e-6);
}

TEST_F(OffsetFreeNmpc, ClonesOnTwoThreadsGiveTheSerialRolloutBitForBit) {
  for (const std::string name : {"converged", "rti"}) {
    SCOPED_TRACE(name);
    const auto controller = experiment_->create_controller(name);
    const auto ekf = make_ekf(kAugmented);
    const Rollout serial = run(*controller, ekf.get());
    Rollout parallel[2];
    std::vector<std::thread> threads;
    for (auto& rollout : parallel) {
      threads.emplace_back(
          [&, c = controller->clone(), e = ekf->clone()]() mutable { rollout = run(*c, e.get()); });
    }
    for (auto& thread : threads)
      thread.join();
    for (const auto& rollout : parallel)
      EXPECT_EQ(rollout.x, serial.x);
  }
}

TEST_F(OffsetFreeNmpc, WithoutAnEstimateTheStatisticsAreUnchanged) {
  const auto controller = experiment_->create_controller("rti");
  EXPECT_FALSE(run(*controller, nullptr).statistics.contains("from_estimate"));
}

}  // namespace
}  // namespace gs
