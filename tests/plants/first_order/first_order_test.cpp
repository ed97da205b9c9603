// The first_order plant: its step response against x(t) = K u (1 - exp(-t/tau)), and the same
// response behind a loop.input_delay of N steps, which must start exactly N steps later.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "plant_test_support.hpp"

namespace gs {
namespace {

class FirstOrderTest : public testing::PlantFixture {
 protected:
  FirstOrderTest() : PlantFixture("first_order") {}

  // x(t) after every interval against the closed form.
  void expect_step_response(double gain, double tau, double u, double d, IntegrationMethod method) {
    const double dt = 0.1;
    integrate(
        {0.0}, dt, 40,
        [&](std::size_t k, const std::vector<double>& x) {
          const double t = static_cast<double>(k + 1) * dt;
          EXPECT_NEAR(x[0], gain * (u + d) * (1.0 - std::exp(-t / tau)), 1e-8) << "at t = " << t;
        },
        method, 1e-11);
  }
};

TEST_F(FirstOrderTest, DeclaresItsVariables) {
  ASSERT_EQ(plant().state_count(), 1u);
  EXPECT_EQ(plant().states()[0].name, "x");
  ASSERT_EQ(plant().input_count(), 1u);
  EXPECT_EQ(plant().inputs()[0].name, "u");
  EXPECT_EQ(plant().inputs()[0].lower, -10.0);
  EXPECT_EQ(plant().inputs()[0].upper, 10.0);
  EXPECT_EQ(plant().nominal_inputs(), std::vector<double>{0.0});
  EXPECT_EQ(plant().nominal_disturbances(), std::vector<double>{0.0});
  EXPECT_EQ(plant().default_parameters(), (std::vector<double>{1.0, 0.5}));
  EXPECT_EQ(plant().parameter_index("tau"), 1u);
  EXPECT_TRUE(plant().has_jacobian());
}

TEST_F(FirstOrderTest, StepResponseIsTheExponentialApproach) {
  inputs_ = {2.0};
  for (const auto method : {IntegrationMethod::cvode_bdf, IntegrationMethod::dp45}) {
    SCOPED_TRACE(std::string(method_name(method)));
    expect_step_response(1.0, 0.5, 2.0, 0.0, method);
  }
}

TEST_F(FirstOrderTest, GainTimeConstantAndLoadDisturbanceEnterAsDeclared) {
  parameters_ = {2.5, 2.0};
  inputs_ = {-1.0};
  disturbances_ = {0.4};
  expect_step_response(2.5, 2.0, -1.0, 0.4, IntegrationMethod::cvode_bdf);
  std::vector<double> j(1);
  plant().jacobian(0.0, std::vector<double>{3.0}, {inputs_, disturbances_, parameters_}, j);
  EXPECT_EQ(j[0], -0.5);
  expect_jacobian_matches_differences({0.7});
}

/// Applies u = 1 from step 0 on, whatever it is shown.
class StepController final : public Controller {
 public:
  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<StepController>(*this);
  }
  void reset() override {}
  void compute(const Observation&, std::span<double> inputs) override { inputs[0] = 1.0; }
  ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double>) override {}
};

std::vector<double> delayed_response(std::size_t delay) {
  const auto experiment = Experiment::parse(R"(
plant: {plugin: first_order}
integrator: {method: dp45, rtol: 1.0e-11, atol: 1.0e-11}
loop:
  dt: 0.1
  controlled: [x]
  input_delay: {u: )" + std::to_string(delay) + R"(}
scenarios:
  step: {steps: 30, setpoints: {x: 1}}
controllers:
  pid: {plugin: pid, settings: {loops: [{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0}]}}
)",
                                            "delay.yaml");
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  PluginPtr<Controller>(nullptr, std::make_unique<StepController>(), "step"));
  Trajectory record(loop.trajectory_columns());
  loop.run(experiment->scenario("step"), 0, false, &record);
  std::vector<double> x;
  for (std::size_t row = 0; row < record.rows(); ++row)
    x.push_back(record.at(row, record.column("x")));
  return x;
}

TEST(FirstOrderDeadTime, TheResponseStartsExactlyNStepsLater) {
  for (const std::size_t delay : {0u, 1u, 4u}) {
    SCOPED_TRACE(delay);
    const std::vector<double> x = delayed_response(delay);
    ASSERT_EQ(x.size(), 30u);
    for (std::size_t k = 0; k < x.size(); ++k) {
      // Row k holds x after step k; the plant has seen u = 1 for k + 1 - delay intervals.
      const double applied = k + 1 > delay ? static_cast<double>(k + 1 - delay) : 0.0;
      const double expected = 1.0 - std::exp(-applied * 0.1 / 0.5);
      if (applied == 0.0) {
        EXPECT_EQ(x[k], 0.0) << "step " << k;  // not a bit of movement before the delay ends
      } else {
        EXPECT_NEAR(x[k], expected, 1e-8) << "step " << k;
      }
    }
  }
}

}  // namespace
}  // namespace gs
