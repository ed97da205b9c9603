// Control metrics against hand-computed responses, and against the closed loop's own cost.

#include <gtest/gtest.h>

#include <cmath>

#include "gainsched/engine/analysis/metrics.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

/// A one-loop, one-input trajectory whose controlled variable, before step k, is y[k]: the state
/// column of row k holds y[k + 1] (the state after step k), as ClosedLoop records it.
Trajectory one_loop(const std::vector<double>& setpoint, const std::vector<double>& y,
                    const std::vector<double>& u, double dt, std::size_t sub_episode = 0,
                    Trajectory* append_to = nullptr) {
  Trajectory local({"sub_episode", "step", "time", "y_sp", "u", "y", "cost"});
  Trajectory& t = append_to ? *append_to : local;
  for (std::size_t k = 0; k < setpoint.size(); ++k) {
    const double after = k + 1 < y.size() ? y[k + 1] : y.back();
    t.append({static_cast<double>(sub_episode), static_cast<double>(k), static_cast<double>(k) * dt,
              setpoint[k], u[k], after, 0.0});
  }
  return local;
}

LoopSettings loop_settings(double dt) {
  LoopSettings loop;
  loop.dt = dt;
  loop.controlled_names = {"y"};
  loop.controlled_states = {0};
  loop.initial_inputs = {0.0};
  return loop;
}

TEST(Metrics, ConstantErrorIntegrates) {
  const std::vector<double> sp(10, 1.0), y(10, 0.0), u(10, 0.0);
  const Trajectory t = one_loop(sp, y, u, 0.5);
  const TrajectoryMetrics m = compute_metrics(t, loop_settings(0.5), {"u"}, {{0.0}});
  ASSERT_EQ(m.steps.size(), 1u);
  const StepMetrics& s = m.steps[0];
  EXPECT_EQ(s.start_step, 0u);
  EXPECT_EQ(s.end_step, 10u);
  EXPECT_TRUE(std::isnan(s.from));
  EXPECT_DOUBLE_EQ(s.to, 1.0);
  EXPECT_DOUBLE_EQ(s.iae, 5.0);                  // 10 steps x |1| x 0.5
  EXPECT_DOUBLE_EQ(s.ise, 5.0);                  // 10 steps x 1^2 x 0.5
  EXPECT_DOUBLE_EQ(s.itae, 11.25);               // (0 + 0.5 + ... + 4.5) x 1 x 0.5
  EXPECT_TRUE(std::isnan(s.overshoot_percent));  // no step in the first segment
  EXPECT_TRUE(std::isnan(s.rise_time));
  EXPECT_TRUE(std::isnan(s.settling_time));  // never within 2 % of |r|
  EXPECT_DOUBLE_EQ(s.final_error, 1.0);
  ASSERT_EQ(m.loops.size(), 1u);
  EXPECT_DOUBLE_EQ(m.loops[0].iae, 5.0);
  EXPECT_DOUBLE_EQ(m.inputs[0].total_variation, 0.0);
}

TEST(Metrics, FirstOrderStepResponse) {
  // r = 0 for steps 0..9, then 1; y_{10+n} = 1 - 0.5^n (a discrete first-order lag, a = 0.5).
  std::vector<double> sp(60, 0.0), y(60, 0.0), u(60, 0.0);
  for (std::size_t k = 10; k < 60; ++k) {
    sp[k] = 1.0;
    y[k] = 1.0 - std::pow(0.5, static_cast<double>(k - 10));
  }
  const Trajectory t = one_loop(sp, y, u, 1.0);
  const TrajectoryMetrics m = compute_metrics(t, loop_settings(1.0), {"u"}, {{0.0}});
  ASSERT_EQ(m.steps.size(), 2u);
  const StepMetrics& before = m.steps[0];
  EXPECT_EQ(before.end_step, 10u);
  EXPECT_DOUBLE_EQ(before.iae, 0.0);
  EXPECT_DOUBLE_EQ(before.settling_time, 0.0);  // r = 0 and y = 0: inside a zero-width band
  const StepMetrics& s = m.steps[1];
  EXPECT_EQ(s.start_step, 10u);
  EXPECT_EQ(s.end_step, 60u);
  EXPECT_DOUBLE_EQ(s.start_time, 10.0);
  EXPECT_DOUBLE_EQ(s.from, 0.0);
  EXPECT_DOUBLE_EQ(s.to, 1.0);
  EXPECT_DOUBLE_EQ(s.overshoot_percent, 0.0);
  // p = 0, 0.5, 0.75, 0.875, 0.9375: 10 % at 0.2, 90 % at 3 + 0.025/0.0625 = 3.4.
  EXPECT_NEAR(s.rise_time, 3.2, 1e-12);
  // |e| = 0.5^n: 0.03125 at n = 5 is the last outside 0.02; 0.015625 at n = 6 is inside:
  // crossing at 5 + (0.03125 - 0.02) / 0.015625 = 5.72.
  EXPECT_NEAR(s.settling_time, 5.72, 1e-12);
  EXPECT_NEAR(s.iae, 2.0, 1e-12);        // sum 0.5^n
  EXPECT_NEAR(s.ise, 4.0 / 3.0, 1e-12);  // sum 0.25^n
  EXPECT_NEAR(s.itae, 2.0, 1e-12);       // sum n 0.5^n
}

TEST(Metrics, OscillatingResponsesUpAndDown) {
  // Step 1 -> 3 at step 2 (size 2), then 3 -> 2 at step 9 (size -1).
  const std::vector<double> sp{1, 1, 3, 3, 3, 3, 3, 3, 3, 2, 2, 2, 2, 2, 2, 2};
  const std::vector<double> y{1,   1,   1,   2,   3.5, 3.2, 2.9, 3.0,
                              3.0, 3.0, 2.5, 1.8, 2.1, 2.0, 2.0, 2.0};
  const std::vector<double> u{0, 1, 3, 2, 2, 2, 2, 2, 2, 2, 2, 5, 5, 5, 5, 5};
  const Trajectory t = one_loop(sp, y, u, 1.0);
  const TrajectoryMetrics m = compute_metrics(t, loop_settings(1.0), {"u"}, {{1.0}});
  ASSERT_EQ(m.steps.size(), 3u);

  const StepMetrics& up = m.steps[1];
  EXPECT_EQ(up.start_step, 2u);
  EXPECT_EQ(up.end_step, 9u);
  EXPECT_DOUBLE_EQ(up.from, 1.0);
  EXPECT_DOUBLE_EQ(up.to, 3.0);
  EXPECT_NEAR(up.overshoot_percent, 25.0, 1e-12);  // (3.5 - 3) / 2
  EXPECT_NEAR(up.rise_time, 1.0 + 0.4 / 0.75 - 0.2, 1e-12);
  // e = 2, 1, -0.5, -0.2, 0.1, 0, 0; band 0.04: leaves for the last time between 0.1 and 0.
  EXPECT_NEAR(up.settling_time, 4.6, 1e-12);
  EXPECT_NEAR(up.iae, 3.8, 1e-12);
  EXPECT_NEAR(up.itae, 0 * 2 + 1 * 1 + 2 * 0.5 + 3 * 0.2 + 4 * 0.1, 1e-12);

  const StepMetrics& down = m.steps[2];
  EXPECT_EQ(down.start_step, 9u);
  EXPECT_DOUBLE_EQ(down.from, 3.0);
  EXPECT_DOUBLE_EQ(down.to, 2.0);
  EXPECT_NEAR(down.overshoot_percent, 20.0, 1e-12);  // 1.8 is 0.2 below 2, the step is 1
  EXPECT_NEAR(down.rise_time, 1.0 + 0.4 / 0.7 - 0.2, 1e-12);
  EXPECT_NEAR(down.settling_time, 3.8, 1e-12);  // e = -1, -0.5, 0.2, -0.1, 0

  // Input segments end before any setpoint change; u_{-1} = the initial input 0.
  ASSERT_EQ(m.input_segments.size(), 3u);
  EXPECT_DOUBLE_EQ(m.input_segments[0].total_variation, 1.0);
  EXPECT_EQ(m.input_segments[1].start_step, 2u);
  EXPECT_DOUBLE_EQ(m.input_segments[1].total_variation, 3.0);
  EXPECT_DOUBLE_EQ(m.input_segments[2].total_variation, 3.0);
  EXPECT_DOUBLE_EQ(m.inputs[0].total_variation, 7.0);
}

TEST(Metrics, NeverCrossingMeansNoOvershootAndUnreachedRiseIsNaN) {
  const std::vector<double> sp{0, 1, 1, 1, 1};
  const std::vector<double> y{0, 0, 0.05, 0.5, 0.6};
  const std::vector<double> u(5, 0.0);
  const TrajectoryMetrics m =
      compute_metrics(one_loop(sp, y, u, 1.0), loop_settings(1.0), {"u"}, {{0.0}});
  ASSERT_EQ(m.steps.size(), 2u);
  EXPECT_DOUBLE_EQ(m.steps[1].overshoot_percent, 0.0);
  EXPECT_TRUE(std::isnan(m.steps[1].rise_time));
  EXPECT_TRUE(std::isnan(m.steps[1].settling_time));
}

TEST(Metrics, SubEpisodesRestartFromTheirInitialStateAndInputs) {
  Trajectory t({"sub_episode", "step", "time", "y_sp", "u", "y", "cost"});
  one_loop({1, 1}, {0, 0}, {2, 2}, 1.0, 0, &t);
  one_loop({1, 1}, {0.5, 0.5}, {2, 2}, 1.0, 1, &t);
  const TrajectoryMetrics m = compute_metrics(t, loop_settings(1.0), {"u"}, {{0.0}, {0.5}});
  ASSERT_EQ(m.steps.size(), 2u);
  EXPECT_EQ(m.steps[1].sub_episode, 1u);
  EXPECT_EQ(m.steps[1].start_step, 0u);
  EXPECT_DOUBLE_EQ(m.steps[0].iae, 2.0);
  EXPECT_DOUBLE_EQ(m.steps[1].iae, 1.0);
  EXPECT_DOUBLE_EQ(m.loops[0].iae, 3.0);
  ASSERT_EQ(m.inputs[0].per_sub_episode.size(), 2u);
  EXPECT_DOUBLE_EQ(m.inputs[0].per_sub_episode[0], 2.0);  // from u_{-1} = 0 to 2
  EXPECT_DOUBLE_EQ(m.inputs[0].per_sub_episode[1], 2.0);
  EXPECT_THROW(compute_metrics(t, loop_settings(1.0), {"u"}, {{0.0}}), Error);
}

TEST(Metrics, CsvAndJsonWriteNaNAsNanAndNull) {
  const std::vector<double> sp(3, 1.0), y(3, 0.0), u(3, 0.0);
  const TrajectoryMetrics m =
      compute_metrics(one_loop(sp, y, u, 1.0), loop_settings(1.0), {"u"}, {{0.0}});
  const std::string csv = step_metrics_csv(m, {{"controller", "pid"}});
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "controller,controlled,sub_episode,start_step,end_step,start_time,from,to,iae,ise,itae,"
            "overshoot_percent,rise_time,settling_time,final_error");
  EXPECT_NE(csv.find("\npid,y,0,0,3,0,nan,1,3,3,3,nan,nan,nan,1\n"), std::string::npos) << csv;
  EXPECT_EQ(step_metrics_csv(m, {}, false), "y,0,0,3,0,nan,1,3,3,3,nan,nan,nan,1\n");
  EXPECT_NE(input_variation_csv(m).find("u,0,0,3,0\n"), std::string::npos);
  const nlohmann::json j = to_json(m);
  EXPECT_TRUE(j["steps"][0]["overshoot_percent"].is_null());
  EXPECT_DOUBLE_EQ(j["steps"][0]["iae"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(j["inputs"][0]["total_variation"].get<double>(), 0.0);
}

// The integral squared errors, weighted as the cost weights them, add up to the closed loop's
// cost when the input-change weights are zero: the metrics use the cost's samples.
TEST(Metrics, SquaredErrorsAddUpToTheClosedLoopCost) {
  const auto experiment = Experiment::parse(R"(
preset: paper
loop: {cost: {input_change: {Tc: 0, Fin: 0}}}
controllers:
  pid:
    plugin: pid
    settings:
      form: velocity
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
        - {measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08,
           bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
)",
                                            "metrics.yaml");
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  experiment->create_controller("pid"));
  const Scenario& scenario = experiment->scenario("training");
  Trajectory trajectory(loop.trajectory_columns());
  const EpisodeResult result = loop.run(scenario, 0, false, &trajectory);
  const TrajectoryMetrics m =
      compute_metrics(trajectory, experiment->loop(), experiment->plant(), scenario);
  const auto& w = experiment->loop().cost.setpoint_error;
  double cost = 0.0;
  for (std::size_t j = 0; j < m.loops.size(); ++j)
    cost += w[j] * m.loops[j].ise / experiment->loop().dt;
  EXPECT_NEAR(cost, result.total_cost, 1e-9 * result.total_cost);
  // Three sub-episodes of three Cb setpoints each, one V setpoint each.
  std::size_t cb_segments = 0;
  for (const auto& s : m.steps)
    cb_segments += s.controlled == "Cb" ? 1 : 0;
  EXPECT_EQ(cb_segments, 9u);
  EXPECT_EQ(m.steps.size(), 12u);
  EXPECT_EQ(m.input_segments.size(), 2u * 9u);
}

}  // namespace
}  // namespace gs
