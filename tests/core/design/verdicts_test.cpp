// Each breakpoint's verdict (passed / warning / failed) from its closed-loop check, its model
// fits and its local gain, and the check window that scales with the local model's tau + theta.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "design_request.hpp"
#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs::design {
namespace {

using ::testing::HasSubstr;

// A first order (K = 1, time constant `tau`) behind three steps of dead time at dt = 0.1, held
// by a PI whose bounds hold SIMC's gains.
std::unique_ptr<Experiment> first_order(double tau) {
  return Experiment::parse(
      fmt::format(R"(plant: {{plugin: first_order, parameters: {{K: 1.0, tau: {}}}}}
integrator: {{method: dp45, rtol: 1.0e-10, atol: 1.0e-10}}
loop:
  dt: 0.1
  controlled: [x]
  input_delay: {{u: 3}}
scenarios:
  s: {{steps: 2, setpoints: {{x: 1.0}}}}
controllers:
  pid:
    plugin: pid
    settings:
      loops: [{{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0,
               bounds: {{kp: [0, 30], tau_i: [0.05, 30], tau_d: [0, 0.5]}}}}]
)",
                  tau),
      "first_order.yaml");
}

TEST(CheckWindow, IsTenTimesTauPlusThetaInStepsWithinItsBounds) {
  EXPECT_EQ(check_window_steps(0.5, 0.35, 0.1), 85u);  // 10 x 0.85 / 0.1
  EXPECT_EQ(check_window_steps(5.0, 0.35, 0.1), 535u);
  EXPECT_EQ(check_window_steps(0.0, 0.05, 0.1), kMinCheckSteps);
  EXPECT_EQ(check_window_steps(1e3, 0.35, 0.1), kMaxCheckSteps);
  EXPECT_EQ(check_window_steps(std::nan(""), 0.35, 0.1), kMinCheckSteps);
}

TEST(Verdicts, AWellDampedFirstOrderDesignPassesEverywhere) {
  const auto experiment = first_order(0.5);
  const GainScheduleDesign design =
      design_gain_schedule(*experiment, make_request("pid", "x", {0.5, 1.0, 1.5, 2.0}));
  ASSERT_EQ(design.points.size(), 4u);
  for (const auto& point : design.points) {
    EXPECT_EQ(point.verdict, Verdict::passed) << fmt::format("{}", fmt::join(point.reasons, "; "));
    EXPECT_TRUE(point.reasons.empty());
    EXPECT_EQ(point.loops[0].check.steps, 85u);
    // SIMC at tau_c = theta: no overshoot to speak of, settled, no final error.
    EXPECT_LT(point.loops[0].check.overshoot_percent, 5.0);
    EXPECT_FALSE(std::isnan(point.loops[0].check.settling_time));
    EXPECT_LT(std::abs(point.loops[0].check.final_error), 1e-3);
  }
  EXPECT_EQ(design.verdicts, (std::array<std::size_t, 3>{4, 0, 0}));
}

TEST(Verdicts, ASlowPlantsCheckWindowGrowsWithItsTimeConstant) {
  const auto slow = first_order(5.0);
  const GainScheduleDesign design =
      design_gain_schedule(*slow, make_request("pid", "x", {1.0, 2.0}));
  for (const auto& point : design.points) {
    EXPECT_EQ(point.loops[0].check.steps, 535u);  // 10 (5 + 0.35) / 0.1
    EXPECT_EQ(point.verdict, Verdict::passed) << fmt::format("{}", fmt::join(point.reasons, "; "));
  }
  // Detuned to tau_c = 2 (closed loop: 2 s behind 0.35 s of delay, 2 % in about 8.4 s), the
  // design passes in the window of the rule but not in the fixed one of before (80 steps,
  // 8 s), which ends before the loop has settled.
  DesignRequest detuned = make_request("pid", "x", {1.0, 2.0});
  detuned.tau_c = 2.0;
  const GainScheduleDesign judged = design_gain_schedule(*slow, detuned);
  detuned.check_steps = 80;
  const GainScheduleDesign cut = design_gain_schedule(*slow, detuned);
  for (std::size_t p = 0; p < 2; ++p) {
    EXPECT_EQ(judged.points[p].verdict, Verdict::passed)
        << fmt::format("{}", fmt::join(judged.points[p].reasons, "; "));
    EXPECT_EQ(cut.points[p].loops[0].check.steps, 80u);
    EXPECT_NE(cut.points[p].verdict, Verdict::passed);
  }
}

TEST(Verdicts, ThePaperCstrFailsAtCb085NearTheFold) {
  const auto experiment =
      Experiment::load(GAINSCHED_SOURCE_DIR "/examples/cstr_paper/setpoint_tracking.yaml");
  DesignRequest request =
      make_request("static_pid", "Cb", {0.1, 0.25, 0.4, 0.55, 0.7, 0.85});  // 0.1:0.85:6
  request.at["V"] = 100.0;
  const GainScheduleDesign design = design_gain_schedule(*experiment, request);
  ASSERT_EQ(design.points.size(), 6u);
  for (std::size_t p = 0; p < 5; ++p)
    EXPECT_EQ(design.points[p].verdict, Verdict::passed) << p;
  const DesignedPoint& fold = design.points[5];
  EXPECT_EQ(fold.verdict, Verdict::failed);
  // Its check runs away (the issue measured 358 % over 80 steps; 355 % over its 20).
  EXPECT_GT(fold.loops[0].check.overshoot_percent, 100.0);
  EXPECT_GT(std::abs(fold.loops[0].check.final_error), 1.0);
  const std::string reasons = fmt::format("{}", fmt::join(fold.reasons, "; "));
  EXPECT_THAT(reasons, HasSubstr("check overshoot"));
  EXPECT_THAT(reasons, HasSubstr("near a fold"));
  EXPECT_EQ(design.verdicts, (std::array<std::size_t, 3>{5, 0, 1}));

  // The thresholds are the request's: with room for any overshoot and final error the point is
  // only a warning (its fit and its small gain).
  for (const char* key : {"overshoot_failed", "final_error_failed"})
    set_verdict_threshold(request.thresholds, key, 1e9);
  const GainScheduleDesign lenient = design_gain_schedule(*experiment, request);
  EXPECT_EQ(lenient.points[5].verdict, Verdict::warning);
}

TEST(Verdicts, AnUnknownOrNegativeThresholdIsRefusedNamingTheKeys) {
  VerdictThresholds t;
  EXPECT_THROW(
      {
        try {
          set_verdict_threshold(t, "overshoot", 10.0);
        } catch (const ConfigError& e) {
          EXPECT_THAT(e.what(), HasSubstr("overshoot_warning, overshoot_failed"));
          throw;
        }
      },
      ConfigError);
  EXPECT_THROW(set_verdict_threshold(t, "fit_error_failed", -1.0), ConfigError);
  set_verdict_threshold(t, "fit_error_failed", 0.7);
  EXPECT_EQ(t.fit_error_failed, 0.7);
}

}  // namespace
}  // namespace gs::design
