// design's warning for an operating point outside a declared constraint
// (operating_point_constraints.cpp): the steady state or the input of a breakpoint beyond a level
// limit, named with the point, the variable, its value and the limit.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "design_request.hpp"
#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/experiment/experiment.hpp"

namespace gs::design {
namespace {

// x = K u at steady state with K = 1: the point x = r has u = r.
std::unique_ptr<Experiment> first_order(const std::string& constraints) {
  return Experiment::parse(
      std::string(R"(plant: {plugin: first_order, parameters: {K: 1.0, tau: 0.5}}
integrator: {method: dp45, rtol: 1.0e-10, atol: 1.0e-10}
loop:
  dt: 0.1
  controlled: [x]
  constraints: )") +
          constraints + R"(
scenarios:
  s: {steps: 2, setpoints: {x: 1.0}}
controllers:
  pid:
    plugin: pid
    settings:
      loops: [{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0,
               bounds: {kp: [0, 30], tau_i: [0.05, 30], tau_d: [0, 0.5]}}]
)",
      "first_order.yaml");
}

TEST(OperatingPointConstraints, APointOutsideALevelLimitIsNamedWithItsValueAndTheLimit) {
  const auto experiment = first_order("{x: {max: 1.2}, u: {min: 0.6, max_rate: 0.01, type: soft}}");
  const GainScheduleDesign design =
      design_gain_schedule(*experiment, make_request("pid", "x", {0.5, 1.0, 1.5}));
  EXPECT_EQ(
      design.constraint_warnings,
      (std::vector<std::string>{
          "operating point x = 0.5: input 'u' = 0.5 is below its min 0.6 (loop.constraints)",
          "operating point x = 1.5: state 'x' = 1.5 is above its max 1.2 (loop.constraints)"}));
}

TEST(OperatingPointConstraints, PointsInsideTheLimitsAndRateLimitsWarnOfNothing) {
  const auto experiment = first_order("{x: {min: 0.4, max: 1.6}, u: {max_rate: 0.01}}");
  const GainScheduleDesign design =
      design_gain_schedule(*experiment, make_request("pid", "x", {0.5, 1.0, 1.5}));
  EXPECT_TRUE(design.constraint_warnings.empty());
}

}  // namespace
}  // namespace gs::design
