// The PID layer's two forms, against values worked out by hand.

#include <gtest/gtest.h>

#include <vector>

#include "gainsched/pid_law.hpp"

namespace gs {
namespace {

// One loop: setpoint 0 -> state 0 -> input 0, dt = 0.5, kp = 2, tau_i = 4, tau_d = 0.5.
class PidLayerTest : public ::testing::Test {
 protected:
  double step(PidLayer& layer, double measurement, double previous_input) {
    History measurements(1, 1);
    measurements.fill(std::vector<double>{measurement});
    History shown(1, 1);
    shown.fill(setpoint_);
    const std::vector<double> previous{previous_input};
    const Observation observation(measurements, shown, setpoint_, previous, 0, 0.0, 0.5);
    std::vector<double> inputs{previous_input};
    layer.compute(observation, gains_, inputs);
    return inputs[0];
  }
  PidLayer make(PidOptions options, double lower = -1e9, double upper = 1e9) {
    return PidLayer({PidLoop{0, 0, 0}}, options, {lower}, {upper});
  }

  std::vector<double> setpoint_{1.0};
  std::vector<PidGains> gains_{{2.0, 4.0, 0.5}};
};

TEST_F(PidLayerTest, VelocityFormTextbookSign) {
  PidLayer pid = make({PidForm::velocity, 1.0, 0.0});
  // First step: no past errors yet, so only the integral term moves u: 10 + 2/4 * 1 * 0.5.
  EXPECT_DOUBLE_EQ(step(pid, 0.0, 10.0), 10.25);
  // e = 0.5: 10.25 + 2 (0.5 - 1) + 0.5 * 0.5 * 0.5 + 2 * 0.5 (0.5 - 2 + 1) / 0.5.
  EXPECT_DOUBLE_EQ(step(pid, 0.5, 10.25), 8.375);
}

TEST_F(PidLayerTest, VelocityFormReferenceSignAndOffset) {
  PidLayer pid = make({PidForm::velocity, -1.0, 1e-6});
  const double first = step(pid, 0.0, 10.0);
  EXPECT_DOUBLE_EQ(first, 10.0 + 2.0 / (4.0 + 1e-6) * 0.5);
  EXPECT_DOUBLE_EQ(step(pid, 0.5, first), first - 1.0 + 2.0 / (4.0 + 1e-6) * 0.25 + 1.0);
}

TEST_F(PidLayerTest, VelocityFormClampsToTheInputBounds) {
  PidLayer pid = make({PidForm::velocity, 1.0, 0.0}, 0.0, 10.1);
  EXPECT_DOUBLE_EQ(step(pid, 0.0, 10.0), 10.1);
}

TEST_F(PidLayerTest, PositionForm) {
  PidLayer pid = make({PidForm::position, 1.0, 0.0});
  // Bias 10 (the input before the first step): 10 + 2 * 1 + (2/4 * 1 * 0.5) + 0.
  EXPECT_DOUBLE_EQ(step(pid, 0.0, 10.0), 12.25);
  // e = 0.5: 10 + 2 * 0.5 + (0.25 + 0.125) + 2 * 0.5 * (0.5 - 1) / 0.5.
  EXPECT_DOUBLE_EQ(step(pid, 0.5, 12.25), 10.375);
}

TEST_F(PidLayerTest, PositionFormStopsIntegratingWhileSaturated) {
  PidLayer pid = make({PidForm::position, 1.0, 0.0}, 0.0, 11.0);
  EXPECT_DOUBLE_EQ(step(pid, 0.0, 10.0), 11.0);
  // The integral did not absorb the saturated step: 10 + 1 + 0.125 - 1.
  EXPECT_DOUBLE_EQ(step(pid, 0.5, 11.0), 10.125);
}

TEST_F(PidLayerTest, ResetForgetsPastErrors) {
  PidLayer pid = make({PidForm::velocity, 1.0, 0.0});
  step(pid, 0.0, 10.0);
  step(pid, 0.5, 10.25);
  pid.reset();
  EXPECT_DOUBLE_EQ(step(pid, 0.0, 10.0), 10.25);
}

TEST(UnitInterval, MapsBothWays) {
  EXPECT_DOUBLE_EQ(from_unit_interval(-1.0, -5.0, 25.0), -5.0);
  EXPECT_DOUBLE_EQ(from_unit_interval(1.0, -5.0, 25.0), 25.0);
  EXPECT_DOUBLE_EQ(from_unit_interval(0.0, -5.0, 25.0), 10.0);
  EXPECT_NEAR(to_unit_interval(3.09, -5.0, 25.0), -0.46066666666666667, 1e-15);
}

}  // namespace
}  // namespace gs
