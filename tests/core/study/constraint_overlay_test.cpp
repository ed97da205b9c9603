// The constraints in the tracking plots (constraint_overlay.cpp, plots.cpp): the limit lines
// per sub-episode and the shaded stretches of the first-order lag's closed-form step response,
// exactly, as the figures' data and scripts write them.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/study/plots.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;

std::unique_ptr<Experiment> example() {
  return Experiment::load(fs::path(GAINSCHED_SOURCE_DIR) / "examples/first_order/constraints.yaml");
}

Trajectory rollout(const Experiment& e, const std::string& controller,
                   const std::string& scenario) {
  ClosedLoop loop(e.plant(), e.loop(), e.integrator(), e.create_controller(controller));
  Trajectory record(loop.trajectory_columns(e.scenario(scenario)));
  loop.run(e.scenario(scenario), 0, false, &record);
  return record;
}

std::string read(const fs::path& file) {
  std::ostringstream s;
  s << std::ifstream(file).rdbuf();
  return s.str();
}

fs::path scratch(const std::string& name) {
  const fs::path out =
      fs::temp_directory_path() / ("gs_constraint_overlay_" + std::to_string(::getpid())) / name;
  fs::remove_all(out);
  fs::create_directories(out);
  return out;
}

// `phases`: x(t) = 3 (1 - exp(-t / 0.5)) from x = 0 in each of two sub-episodes of 15 steps of
// 0.1. The first allows x <= 2.5, crossed at 0.5 ln 6 = 0.896: samples k = 9 .. 14 shaded,
// [0.9, 1.5). The second allows x <= 2.0, crossed at 0.5 ln 3 = 0.549: its samples k = 6 .. 14,
// [1.5 + 0.6, 3.0). u = 1.5 stays inside [-2, 2]: its limits are drawn, nothing is shaded.
TEST(ConstraintOverlay, TheTrackingFigureDrawsTheLimitsPerSubEpisodeAndShadesTheViolations) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "gnuplot is not installed";
  const auto e = example();
  const fs::path out = scratch("phases");
  std::string problem;
  const auto figures =
      write_rollout_plots(*e, "hold", "phases", rollout(*e, "hold", "phases"), out, problem);
  EXPECT_EQ(problem, "");
  EXPECT_EQ(figures.size(), 2u);  // PNG and SVG of the tracking plot
  const fs::path data = out / "plots" / "data";
  EXPECT_EQ(read(data / "limits__phases__x.csv"), "t_start,t_end,limit\n0,1.5,2.5\n1.5,3,2\n");
  EXPECT_EQ(read(data / "limits__phases__u.csv"),
            "t_start,t_end,limit\n0,1.5,-2\n0,1.5,2\n1.5,3,-2\n1.5,3,2\n");
  const std::string script = read(data / "tracking_phases.gp");
  EXPECT_THAT(script, testing::HasSubstr(
                          "set object 1 rect from first 0.9, graph 0 to first 1.5, graph 1 behind "
                          "fc rgb \"#1f77b4\" fs transparent solid 0.15 noborder\n"
                          "set object 2 rect from first 2.1, graph 0 to first 3, graph 1 behind "
                          "fc rgb \"#1f77b4\" fs transparent solid 0.15 noborder\n"
                          "set ylabel \"x [1]\"\n"));
  EXPECT_THAT(script, testing::HasSubstr("limits__phases__x.csv\" using \"t_start\":\"limit\""));
  EXPECT_THAT(script, testing::HasSubstr("limits__phases__u.csv\" using \"t_start\":\"limit\""));
  // The u panel has nothing to shade; nothing of the x panel's objects is left for it.
  EXPECT_EQ(script.find("set object 3"), std::string::npos);
  EXPECT_THAT(script,
              testing::HasSubstr("title \"phases: one rollout; shaded: a limit violated\""));
  EXPECT_THAT(script, testing::HasSubstr("noborder\nset ylabel \"x [1]\"\nplot "));
  fs::remove_all(out);
}

// Two controllers on `step`, each shaded in its own colour where its rollouts violated: the PI
// loop's u above its soft max 2 at step 1 only (docs/constraints.md), the hold's x from 0.9 to the
// end. A study's band has a rollout per seed; a step is shaded when any of them violated it.
TEST(ConstraintOverlay, EachControllerShadesTheStepsTheLoopMeasured) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "gnuplot is not installed";
  const auto e = example();
  StudyResult result;
  result.plan.controllers = {"pid", "hold"};
  result.plan.test_scenarios = {"step"};
  result.plan.seeds = 2;
  for (const auto& [controller, rollout_of] : std::vector<std::pair<std::string, std::string>>{
           {"pid", "pid"}, {"hold", "hold"}, {"hold", "pid"}}) {
    StudyEvaluation evaluation;
    evaluation.controller = controller;
    evaluation.scenario = "step";
    evaluation.first_rollout = rollout(*e, rollout_of, "step");
    result.evaluations.push_back(std::move(evaluation));
  }
  const fs::path out = scratch("step");
  std::string problem;
  write_plots(*e, result, out, problem);
  EXPECT_EQ(problem, "");
  const std::string script = read(out / "plots" / "data" / "tracking_step.gp");
  EXPECT_THAT(script, testing::HasSubstr(
                          "set object 1 rect from first 0.9, graph 0 to first 3, graph 1 behind "
                          "fc rgb \"#d62728\" fs transparent solid 0.15 noborder\n"
                          "set ylabel \"x [1]\"\n"));
  EXPECT_THAT(script, testing::HasSubstr(
                          "set object 1 rect from first 0.1, graph 0 to first 0.2, graph 1 behind "
                          "fc rgb \"#1f77b4\" fs transparent solid 0.15 noborder\n"
                          "set object 2 rect from first 0.1, graph 0 to first 0.2, graph 1 behind "
                          "fc rgb \"#d62728\" fs transparent solid 0.15 noborder\n"
                          "set ylabel \"u [1]\"\n"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace gs
