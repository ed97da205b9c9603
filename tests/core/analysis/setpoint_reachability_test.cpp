// Unreachable setpoints on the paper's CSTR: the high operating point's Cb* = 0.88 is above the
// largest steady Cb at V = 100 (0.8555 at Tc near 395 K, where dCb/dTc vanishes), the normal
// test's setpoints are all steady states; the check follows the pairing of a controller with loops.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "gainsched/engine/analysis/setpoint_reachability.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "reference_pid.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<Experiment> paper() {
  return Experiment::parse(
      "preset: paper\ncontrollers:\n  pid:\n    plugin: pid\n    settings:\n      " +
          gs::testing::kReferencePidLoops + "\n",
      "setpoint_reachability.yaml");
}

TEST(SetpointReachability, HighOperatingPointIsAboveTheLargestSteadyCb) {
  const auto experiment = paper();
  const auto found = unreachable_setpoints(*experiment, {&experiment->scenario("test_high_op")});
  ASSERT_EQ(found.size(), 1u);
  const UnreachableSetpoint& r = found.front();
  EXPECT_EQ(r.scenario, "test_high_op");
  EXPECT_EQ(r.variable, "Cb");
  EXPECT_EQ(r.setpoint, 0.88);
  EXPECT_EQ(r.from_step, 40u);  // blocks [0.45, 0.88, 0.88]: the change to 0.88 at step 40
  EXPECT_TRUE(r.above);
  EXPECT_NEAR(r.reachable, 0.8555131, 2e-6);
  const std::size_t tc = experiment->plant().input_index("Tc");
  EXPECT_NEAR(r.inputs[tc], 395.4, 0.2);
  EXPECT_THAT(
      r.message,
      HasSubstr(
          "scenario 'test_high_op' (from step 40): the setpoint Cb = "
          "0.88 is not a steady state the plant can reach: the largest "
          "steady Cb is about 0.8555, at Tc = 395 K, Fin = 100 m3/min (with V = 100; the other "
          "inputs, disturbances and parameters held)"));
}

TEST(SetpointReachability, NormalTestHasNoWarning) {
  const auto experiment = paper();
  EXPECT_TRUE(unreachable_setpoints(*experiment, {&experiment->scenario("test")}).empty());
}

TEST(SetpointReachability, EachSetpointIsSolvedOnceAndReportedWhereverUsed) {
  const auto experiment = paper();
  // The normal training scenario reaches 0.86 in its first sub-episode, the extended one 0.9.
  const auto found = unreachable_setpoints(
      *experiment, {&experiment->scenario("training"), &experiment->scenario("training_extended"),
                    &experiment->scenario("test_high_op"), &experiment->scenario("test_high_op")});
  std::vector<std::string> messages;
  for (const auto& r : found)
    messages.push_back(r.message.substr(0, r.message.find(':')));
  EXPECT_THAT(messages, ::testing::ElementsAre("scenario 'training' (sub-episode 0, from step 80)",
                                               "scenario 'training_extended' (sub-episode 0, from "
                                               "step 40)",
                                               "scenario 'test_high_op' (from step 40)",
                                               "scenario 'test_high_op' (from step 40)"));
  EXPECT_EQ(found[0].setpoint, 0.86);
  EXPECT_EQ(found[1].setpoint, 0.9);
  // One branch end, to the walk's precision, from either scenario's initial state; the same tuple
  // (test_high_op twice) is solved once and reported twice.
  EXPECT_NEAR(found[1].reachable, found[2].reachable, 2e-6);
  EXPECT_EQ(found[2].reachable, found[3].reachable);
  EXPECT_EQ(found[2].message, found[3].message);
}

TEST(SetpointReachability, BelowTheSmallestSteadyValue) {
  // V is held by Fin in [0, 200] against a fixed outflow: V = 1e4 needs Fin beyond its bound.
  const auto experiment = paper();
  Scenario s = experiment->scenario("test");
  for (auto& sub : s.sub_episodes) {
    const std::size_t v = 1;  // loop.controlled is [Cb, V]
    sub.setpoints[v] = StepSchedule(-5.0);
  }
  const auto found = unreachable_setpoints(*experiment, {&s});
  ASSERT_FALSE(found.empty());
  EXPECT_EQ(found.front().variable, "V");
  EXPECT_FALSE(found.front().above);
  EXPECT_THAT(found.front().message, HasSubstr("the smallest steady V is about"));
}

}  // namespace
}  // namespace gs
