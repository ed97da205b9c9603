// The "optimise locally" rule: each point's gains tuned by an optimizer plugin on the point's
// closed-loop check, starting from the tuning rule's gains.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include <fmt/format.h>

#include "design_request.hpp"
#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/experiment/experiment.hpp"

namespace gs::design {
namespace {

// The first-order plant behind three steps of dead time (K = 1, tau = 0.5 s, dt = 0.1 s), one
// breakpoint at x = 1, SIMC PI then DE on the check (10 steps at the point, then a step).
GainScheduleDesign optimised_design(std::uint64_t seed) {
  const auto experiment =
      Experiment::load(GAINSCHED_SOURCE_DIR "/examples/first_order/dead_time.yaml");
  DesignRequest request = make_request("static_pid", "x", {1.0});
  request.optimise = LocalOptimisation{"de", "{popsize: 5, maxiter: 20, tol: 0}", 200, seed};
  return design_gain_schedule(*experiment, request);
}

TEST(LocalOptimisation, BeatsSimcOnItsOwnCheckAndDependsOnTheSeedAlone) {
  const GainScheduleDesign design = optimised_design(7);
  ASSERT_EQ(design.points.size(), 1u);
  const DesignedPoint& point = design.points[0];
  EXPECT_EQ(point.rule, "simc-pi, optimised by de");
  // SIMC's gains are still the rule's (kp = tau / (K (tau_c + theta)) = 0.5 / 0.7) and DE's
  // first candidate; what DE finds costs less on the same check.
  EXPECT_NEAR(point.loops[0].designed.kp, 0.5 / 0.7, 1e-9);
  ASSERT_TRUE(std::isfinite(point.rule_cost));
  EXPECT_LT(point.optimised_cost, 0.9 * point.rule_cost);
  EXPECT_NE(point.loops[0].written.kp, point.loops[0].designed.kp);
  // The table holds the optimised gains.
  EXPECT_NE(design.table_yaml.find(fmt::format("kp: [{}]", point.loops[0].written.kp)),
            std::string::npos)
      << design.table_yaml;

  const GainScheduleDesign again = optimised_design(7);
  EXPECT_EQ(again.points[0].optimised_cost, point.optimised_cost);
  EXPECT_EQ(again.points[0].loops[0].written.kp, point.loops[0].written.kp);
  EXPECT_EQ(again.points[0].loops[0].written.tau_i, point.loops[0].written.tau_i);
  EXPECT_EQ(again.points[0].loops[0].written.tau_d, point.loops[0].written.tau_d);
}

// The paper's CSTR over three breakpoints with --optimise de's defaults (DE's population and the
// budget scaled with the six gains, each point its own seed).
GainScheduleDesign cstr_design(double smoothness) {
  const auto experiment =
      Experiment::load(GAINSCHED_SOURCE_DIR "/examples/cstr_paper/setpoint_tracking.yaml");
  DesignRequest request = make_request("static_pid", "Cb", {0.25, 0.55, 0.85});
  request.at["V"] = 100.0;
  request.optimise = LocalOptimisation{"de", "{}", 0, 3, smoothness};
  return design_gain_schedule(*experiment, request);
}

// Without the smoothness term, computed once for the two tests below.
const GainScheduleDesign& unsmoothed_cstr_design() {
  static const GainScheduleDesign design = cstr_design(0.0);
  return design;
}

TEST(LocalOptimisation, DefaultsSearchEachPointApartAndNeverLoseToTheRule) {
  const GainScheduleDesign& design = unsmoothed_cstr_design();
  ASSERT_EQ(design.points.size(), 3u);
  for (std::size_t p = 0; p < 3; ++p) {
    const DesignedPoint& point = design.points[p];
    ASSERT_TRUE(std::isfinite(point.rule_cost)) << p;
    EXPECT_LE(point.optimised_cost, point.rule_cost) << p;
    for (std::size_t q = 0; q < p; ++q) {
      EXPECT_NE(point.optimise_seed, design.points[q].optimise_seed);
      // The local models differ, and so do the gains found.
      ASSERT_NE(point.loops[0].model.gain, design.points[q].loops[0].model.gain);
      EXPECT_NE(point.loops[0].written.kp, design.points[q].loops[0].written.kp) << p << q;
      EXPECT_NE(point.loops[0].written.tau_i, design.points[q].loops[0].written.tau_i) << p << q;
    }
  }
  // Near the fold the rule's check runs away; the search's does not.
  EXPECT_GT(design.points[2].rule_cost, 10.0);
  EXPECT_LT(design.points[2].optimised_cost, 0.01 * design.points[2].rule_cost);
}

TEST(LocalOptimisation, TheSmoothnessTermShrinksTheJumpsBetweenBreakpoints) {
  const auto jumps = [](const GainScheduleDesign& design) {
    double sum = 0.0;
    for (std::size_t p = 1; p < design.points.size(); ++p) {
      const double before = design.points[p - 1].loops[0].written.kp;
      const double jump = (design.points[p].loops[0].written.kp - before) / before;
      sum += jump * jump;
    }
    return sum;
  };
  const GainScheduleDesign& rough = unsmoothed_cstr_design();
  const GainScheduleDesign smooth = cstr_design(1.0);
  EXPECT_LT(jumps(smooth), 0.5 * jumps(rough)) << jumps(smooth) << " " << jumps(rough);
  for (const auto& point : smooth.points)
    EXPECT_LE(point.optimised_cost, point.rule_cost);
}

}  // namespace
}  // namespace gs::design
