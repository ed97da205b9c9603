// Constraints measured by the closed loop (closed_loop.cpp): the metrics of a run against the
// first-order plant's closed-form step response, the rate limit the loop enforces, the margin
// columns of a trajectory, and a constraint that never binds changing nothing, bitwise, for
// every controller type shipped.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/constraints.hpp"
#include "gainsched/engine/loop/rollouts.hpp"

namespace gs {
namespace {

std::string first_order(const std::string& loop_extra, const std::string& controller,
                        std::size_t steps = 30) {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
integrator: {method: dopri5, rtol: 1.0e-12, atol: 1.0e-12}
loop: {dt: 0.1, controlled: [x], )" +
         loop_extra + "}\nscenarios: {step: {steps: " + std::to_string(steps) +
         ", setpoints: {x: 0}}}\ncontrollers: {c: " + controller + "}\n";
}

// x(t) = 3 (1 - exp(-t / 0.5)) under u = 1.5 crosses 2.5 at t* = 0.5 ln 6 = 0.896: samples
// k = 9 .. 29 are above (constraints_test.cpp derives the same numbers).
TEST(ConstraintMeasuring, ARunsMetricsMatchTheClosedFormStepResponse) {
  const auto e =
      Experiment::parse(first_order("constraints: {x: {max: 2.5}}",
                                    "{plugin: open_loop, settings: {inputs: {u: [1.5]}}}"),
                        "step.yaml");
  ClosedLoop loop(e->plant(), e->loop(), e->integrator(), e->create_controller("c"));
  const Scenario& scenario = e->scenario("step");
  Trajectory record(loop.trajectory_columns(scenario));
  const EpisodeResult result = loop.run(scenario, 0, false, &record);
  ASSERT_EQ(result.violations.size(), 1u);
  const ViolationMetrics& m = result.violations[0].level;
  const auto x = [](double t) { return 3.0 * (1.0 - std::exp(-t / 0.5)); };
  double integrated = 0.0;
  for (int k = 9; k < 30; ++k)
    integrated += 0.1 * (x(0.1 * k) - 2.5);
  EXPECT_EQ(m.steps_violated, 21u);
  EXPECT_NEAR(m.largest_violation, x(2.9) - 2.5, 1e-9);
  EXPECT_NEAR(
      m.integrated_violation,
      0.1 * (21 * 0.5 - 3.0 * std::exp(-1.8) * (1.0 - std::exp(-4.2)) / (1.0 - std::exp(-0.2))),
      1e-9);
  EXPECT_NEAR(m.integrated_violation, integrated, 1e-9);
  ASSERT_TRUE(m.first_violation_time.has_value());
  EXPECT_NEAR(*m.first_violation_time, 0.9, 1e-12);
  EXPECT_EQ(result.violations[0].rate, ViolationMetrics{});
  EXPECT_EQ(loop.violations(), result.violations);
  // The margin column is that of the row's state, the state after the step.
  const std::size_t margin = record.column("margin_x");
  ASSERT_EQ(margin, record.columns().size() - 1);
  for (std::size_t r = 0; r < record.rows(); ++r) {
    EXPECT_NEAR(record.at(r, margin), 2.5 - x(0.1 * static_cast<double>(r + 1)), 1e-9)
        << "row " << r;
  }
  // total_cost() measures the same.
  loop.total_cost(scenario, 0, false);
  EXPECT_EQ(loop.violations(), result.violations);
}

TEST(ConstraintMeasuring, TheLoopEnforcesARateLimitAndReportsTheExcessRequested) {
  // Requests 0, 3, 3, -1, -1 from u_-1 = 0 under max_rate 1: applied 0, 1, 2, 1, 0; the moves
  // asked for (request - input applied before) 0, 3, 2, -3, -2.
  const auto e = Experiment::parse(
      first_order("constraints: {u: {max_rate: 1.0}}",
                  "{plugin: open_loop, settings: {inputs: {u: [0, 3, 3, -1, -1]}}}", 5),
      "rate.yaml");
  ClosedLoop loop(e->plant(), e->loop(), e->integrator(), e->create_controller("c"));
  const Scenario& scenario = e->scenario("step");
  Trajectory record(loop.trajectory_columns(scenario));
  const EpisodeResult result = loop.run(scenario, 0, false, &record);
  const std::size_t u = record.column("u");
  const std::size_t rate = record.column("rate_margin_u");
  const std::vector<double> applied = {0, 1, 2, 1, 0};
  const std::vector<double> margins = {1, -2, -1, -2, -1};
  ASSERT_EQ(record.rows(), 5u);
  for (std::size_t r = 0; r < 5; ++r) {
    EXPECT_EQ(record.at(r, u), applied[r]) << "row " << r;
    EXPECT_EQ(record.at(r, rate), margins[r]) << "row " << r;
  }
  const ViolationMetrics& m = result.violations[0].rate;
  EXPECT_EQ(m.steps_violated, 4u);
  EXPECT_EQ(m.largest_violation, 2.0);
  EXPECT_DOUBLE_EQ(m.integrated_violation, (2.0 + 1.0 + 2.0 + 1.0) * 0.1);
  EXPECT_EQ(m.first_violation_time, std::optional<double>(0.1));
  EXPECT_FALSE(record.columns().back() == "margin_u");  // no level limit: no level column
}

TEST(ConstraintMeasuring, InputBoundsThePlantClipsAreNoViolation) {
  // u in [-10, 10]: a request of 50 is clipped to 10, one move of 10 within max_rate 10.
  const auto e =
      Experiment::parse(first_order("constraints: {u: {max: 10, max_rate: 10}}",
                                    "{plugin: open_loop, settings: {inputs: {u: [50]}}}", 3),
                        "clip.yaml");
  ClosedLoop loop(e->plant(), e->loop(), e->integrator(), e->create_controller("c"));
  const EpisodeResult result = loop.run(e->scenario("step"), 0, false);
  EXPECT_EQ(result.violations[0], ViolationSummary{});
}

TEST(ConstraintMeasuring, ASubEpisodesTighterLimitAppliesOnlyThere) {
  const auto e = Experiment::parse(std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}
loop: {dt: 0.1, controlled: [x], constraints: {u: {max: 2}}}
scenarios:
  phases:
    setpoints: {x: 0}
    sub_episodes: [{steps: 3}, {steps: 4, constraints: {u: {max: 1}}}]
controllers: {c: {plugin: open_loop, settings: {inputs: {u: [1.5]}}}}
)",
                                   "phases.yaml");
  ClosedLoop loop(e->plant(), e->loop(), e->integrator(), e->create_controller("c"));
  const EpisodeResult result = loop.run(e->scenario("phases"), 0, false);
  const ViolationMetrics& m = result.violations[0].level;
  EXPECT_EQ(m.steps_violated, 4u);
  EXPECT_DOUBLE_EQ(m.largest_violation, 0.5);
  EXPECT_DOUBLE_EQ(m.integrated_violation, 4 * 0.5 * 0.1);
  // Time runs on from the scenario's start: the second sub-episode begins at 3 dt.
  ASSERT_TRUE(m.first_violation_time.has_value());
  EXPECT_DOUBLE_EQ(*m.first_violation_time, 0.30000000000000004);
}

// The CSTR examples' controllers (cirl, pid, mlp, gain_table) and an open_loop, with and
// without limits far from anything the plant reaches: trajectories and costs bitwise equal.
std::unique_ptr<Experiment> cstr(const std::string& constraints) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gs_constraints_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "loose.yaml";
  std::ofstream(file) << "include: \"" << GAINSCHED_SOURCE_DIR
                      << "/examples/cstr_paper/gain_schedule.yaml\"\n"
                      << "name: loose\nloop: {" << constraints << "}\n"
                      << R"(scenarios:
  short:
    setpoints: {V: 100}
    sub_episodes:
      - {steps: 6, setpoints: {Cb: 0.3}}
      - {steps: 6, setpoints: {Cb: 0.7}}
controllers:
  hold: {plugin: open_loop, settings: {inputs: {Tc: [300, 305], Fin: [100, 100]}}}
  nmpc_rti: {plugin: nmpc, settings: {horizon: 10, mode: real_time}}
  nmpc: {plugin: nmpc, settings: {horizon: 10}}
)";
  auto experiment = Experiment::load(file);
  std::filesystem::remove_all(dir);
  return experiment;
}

// Limits far from anything the CSTR reaches.
const char* const kLoose =
    "constraints: {T: {min: 0, max: 10000}, Ca: {max: 100, type: soft}, "
    "Tc: {min: 0, max: 10000, max_rate: 10000}, Fin: {max_rate: 10000}}";

// The `short` scenario with noise (seed 7) by controller `name` of `e`, and its trajectory.
struct NoisyRun {
  std::unique_ptr<ClosedLoop> loop;
  Trajectory record;
  EpisodeResult result;
};

NoisyRun run_short(const Experiment& e, const std::string& name) {
  auto loop =
      std::make_unique<ClosedLoop>(e.plant(), e.loop(), e.integrator(), e.create_controller(name));
  Trajectory record(loop->trajectory_columns());
  const EpisodeResult result = loop->run(e.scenario("short"), 7, true, &record);
  return {std::move(loop), std::move(record), result};
}

TEST(ConstraintMeasuring, AConstraintThatNeverBindsChangesNothingForEveryController) {
  const auto plain = cstr("");
  const auto loose = cstr(kLoose);
  ASSERT_EQ(loose->loop().constraints.size(), 4u);
  for (const std::string name : {"cirl", "static_pid", "pure_rl", "designed_simc_pi", "hold"}) {
    SCOPED_TRACE(name);
    NoisyRun a = run_short(*plain, name);
    NoisyRun b = run_short(*loose, name);
    const EpisodeResult& ra = a.result;
    const EpisodeResult& rb = b.result;
    const Trajectory& ta = a.record;
    const Trajectory& tb = b.record;
    EXPECT_EQ(ra.total_cost, rb.total_cost);
    EXPECT_EQ(ra.sub_episode_costs, rb.sub_episode_costs);
    EXPECT_EQ(ta.values(), tb.values());
    ASSERT_EQ(rb.violations.size(), 4u);
    for (const ViolationSummary& s : rb.violations)
      EXPECT_EQ(s, ViolationSummary{});
    const Rollouts rollouts = run_rollouts(*b.loop, loose->scenario("short"), 7, 2, true);
    EXPECT_EQ(rollouts.violations.size(), 2u);
  }
}

// nmpc plans within the limits. In real time they are penalties in their zero piece and the
// plant's bounds, so its QP and trajectory are the same bit for bit. Converged, the slacks and
// move rows are variables and rows of Ipopt's problem: its barrier terms change the iterates, so
// the trajectory agrees to the solver's tolerance (1e-8), not bitwise.
TEST(ConstraintMeasuring, AConstraintThatNeverBindsChangesNoNmpcPlan) {
  const auto plain = cstr("");
  const auto loose = cstr(kLoose);
  for (const std::string name : {"nmpc_rti", "nmpc"}) {
    SCOPED_TRACE(name);
    const NoisyRun a = run_short(*plain, name);
    const NoisyRun b = run_short(*loose, name);
    const Trajectory& ta = a.record;
    const Trajectory& tb = b.record;
    for (const ViolationSummary& v : b.result.violations)
      EXPECT_EQ(v, ViolationSummary{});
    if (name == "nmpc_rti") {
      EXPECT_EQ(a.result.total_cost, b.result.total_cost);
      EXPECT_EQ(ta.values(), tb.values());
      continue;
    }
    EXPECT_NEAR(b.result.total_cost, a.result.total_cost, 1e-6 * a.result.total_cost);
    // Every column but the Ipopt iterations each step took, which the extra terms change.
    ASSERT_EQ(ta.rows(), tb.rows());
    const std::size_t iterations = ta.column("nmpc_iterations");
    for (std::size_t k = 0; k < ta.rows(); ++k) {
      for (std::size_t c = 0; c < ta.columns().size(); ++c) {
        if (c != iterations) {
          EXPECT_NEAR(tb.at(k, c), ta.at(k, c), 1e-6 * (1.0 + std::abs(ta.at(k, c))))
              << k << " " << c;
        }
      }
    }
  }
}

}  // namespace
}  // namespace gs
