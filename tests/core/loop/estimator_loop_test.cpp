// A controller's `estimator:` in the closed loop (docs/estimation.md#estimators-in-the-loop): the
// loop's `<name>_hat` columns are what `gainsched analyze estimate` replays from the same
// trajectory, the estimate is the same on two threads, it converges with ideal sensors, a PID
// reads the filtered state, the loop does not allocate per step, and what is refused.

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "allocation_counter.hpp"
#include "gainsched/engine/analysis/estimation_replay.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

// The first-order plant behind a dead time of 2 steps, a PID with and without an ekf, `sensor`
// the sensor of x.
std::string first_order(const std::string& sensor, const std::string& scenario_extra = "") {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: {K: 1.0, tau: 0.5}}
integrator: {method: dopri5, rtol: 1.0e-10, atol: 1.0e-10}
loop: {dt: 0.1, controlled: [x], input_delay: {u: 2}, cost: {setpoint_error: {x: 1.0}},
       measurements: {x: )" +
         sensor + R"(}}
scenarios:
  step:
    steps: 40
    setpoints: {x: {steps: [0, 20], values: [1.0, -0.5]}})" +
         scenario_extra + R"(
    sub_episodes: [{}, {initial_state: {x: 0.3}}]
controllers:
  plain: {plugin: pid, settings: {loops: [{measured: x, input: u, kp: 0.7, tau_i: 0.5, tau_d: 0}]}}
  filtered:
    plugin: pid
    settings: {loops: [{measured: x, input: u, kp: 0.7, tau_i: 0.5, tau_d: 0}]}
    estimator: {plugin: ekf, settings: {process_noise: {x: 0.01}}}
)";
}

// `text` (which includes an example by its absolute path) loaded from a file named `tag`.
std::unique_ptr<Experiment> load(const std::string& text, const std::string& tag) {
  const auto folder = std::filesystem::temp_directory_path() /
                      ("gainsched-estimator-loop-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder);
  const auto file = folder / (tag + ".yaml");
  std::ofstream(file) << text;
  return Experiment::load(file);
}

struct Rollout {
  Trajectory trajectory;
  EpisodeResult result;
};

Rollout simulate(const Experiment& e, const std::string& controller, std::uint64_t seed = 3) {
  ClosedLoop loop(e.plant(), e.loop(), e.integrator(), e.create_controller(controller));
  loop.set_estimator(e.create_estimator(controller), e.estimator_measurements());
  const Scenario& scenario = e.scenario("step");
  Rollout run{Trajectory(loop.trajectory_columns(scenario)), {}};
  run.result = loop.run(scenario, seed, true, &run.trajectory);
  return run;
}

TEST(EstimatorLoop, HatColumnsAreTheReplayOfTheSameTrajectory) {
  const auto e = Experiment::parse(first_order("{std_dev: 0.05}"), "filtered.yaml");
  const Rollout run = simulate(*e, "filtered");
  const auto& columns = run.trajectory.columns();
  ASSERT_EQ(columns[columns.size() - 2], "x_meas");
  ASSERT_EQ(columns.back(), "x_hat");
  EstimationRequest request;
  request.settings = e->controller_spec("filtered").estimator->at("settings");
  request.measurements = e->estimator_measurements();
  request.scenario = "step";
  const EstimationReplay replay = replay_estimator(*e, run.trajectory, request);
  const std::size_t loop_hat = run.trajectory.column("x_hat");
  const std::size_t replayed = replay.trajectory.columns().size() - 1;
  ASSERT_EQ(run.trajectory.rows(), 80u);
  for (std::size_t r = 0; r < run.trajectory.rows(); ++r)
    ASSERT_EQ(run.trajectory.at(r, loop_hat), replay.trajectory.at(r, replayed)) << "row " << r;
  // The summaries agree too: one error summary for both.
  const nlohmann::json loop_errors = run.result.estimation.to_json(std::vector<std::string>{"x"});
  EXPECT_EQ(loop_errors, replay.summary["estimation_error"]);
}

TEST(EstimatorLoop, AReplayReplacesTheRecordedEstimates) {
  const auto e = Experiment::parse(first_order("{std_dev: 0.05}"), "filtered.yaml");
  const Rollout run = simulate(*e, "filtered");
  EstimationRequest request;
  request.settings = e->controller_spec("filtered").estimator->at("settings");
  request.measurements = e->estimator_measurements();
  request.scenario = "step";
  // The loop's own estimator replayed gives the recorded trajectory back, column for column and
  // bit for bit: one x_hat, not the loop's and the replay's side by side.
  const EstimationReplay same = replay_estimator(*e, run.trajectory, request);
  EXPECT_EQ(same.trajectory.columns(), run.trajectory.columns());
  EXPECT_EQ(same.trajectory.values(), run.trajectory.values());
  EXPECT_EQ(same.summary["replaced_columns"], nlohmann::json::array({"x_hat"}));
  // Another estimator, which also estimates the load d: its x_hat where the loop's was, then d_hat.
  request.settings =
      ConfigNode::parse("{augment: [d], process_noise: {x: 0.01, d: 0.05}}", "other settings");
  const EstimationReplay other = replay_estimator(*e, run.trajectory, request);
  std::vector<std::string> expected = run.trajectory.columns();
  expected.push_back("d_hat");
  ASSERT_EQ(other.trajectory.columns(), expected);
  const std::size_t hat = run.trajectory.column("x_hat");
  std::size_t differing = 0;
  for (std::size_t r = 0; r < run.trajectory.rows(); ++r)
    differing += other.trajectory.at(r, hat) != run.trajectory.at(r, hat) ? 1 : 0;
  EXPECT_GT(differing, 0u);
  // A trajectory without estimates gets the replay's after its last column, as before.
  const auto plain = Experiment::parse(first_order("{std_dev: 0.05}"), "plain.yaml");
  ClosedLoop loop(plain->plant(), plain->loop(), plain->integrator(),
                  plain->create_controller("plain"));
  Trajectory unfiltered(loop.trajectory_columns(plain->scenario("step")));
  loop.run(plain->scenario("step"), 3, true, &unfiltered);
  const EstimationReplay appended = replay_estimator(*e, unfiltered, request);
  expected = unfiltered.columns();
  expected.insert(expected.end(), {"x_hat", "d_hat"});
  EXPECT_EQ(appended.trajectory.columns(), expected);
  EXPECT_FALSE(appended.summary.contains("replaced_columns"));
}

TEST(EstimatorLoop, EstimatesAreTheSameOnTwoThreads) {
  const auto e = Experiment::parse(first_order("{std_dev: 0.05}"), "filtered.yaml");
  const Rollout a = simulate(*e, "filtered", 7);
  const Rollout b = simulate(*e, "filtered", 8);
  Rollout c, d;
  std::thread first([&] { c = simulate(*e, "filtered", 7); });
  std::thread second([&] { d = simulate(*e, "filtered", 8); });
  first.join();
  second.join();
  EXPECT_EQ(a.trajectory.values(), c.trajectory.values());
  EXPECT_EQ(b.trajectory.values(), d.trajectory.values());
  EXPECT_NE(a.trajectory.values(), b.trajectory.values());
}

TEST(EstimatorLoop, WithIdealSensorsTheEstimateConvergesToTheState) {
  const auto e = Experiment::parse(first_order("{}"), "ideal.yaml");
  const Rollout run = simulate(*e, "filtered");
  const std::size_t x = run.trajectory.column("x");
  const std::size_t hat = run.trajectory.column("x_hat");
  // Row r's x is x_{k+1}, its x_hat the estimate of x_k: the last row's estimate against the
  // state the row before ends with.
  const std::size_t last = run.trajectory.rows() - 1;
  EXPECT_LT(std::abs(run.trajectory.at(last, hat) - run.trajectory.at(last - 1, x)), 1e-9);
  const nlohmann::json errors = run.result.estimation.to_json(std::vector<std::string>{"x"});
  EXPECT_LT(errors["x"]["max_error"].get<double>(), 1e-6);
}

TEST(EstimatorLoop, APidReadsTheFilteredStateUnderSensorNoise) {
  const auto e = Experiment::parse(first_order("{std_dev: 0.1}"), "noisy.yaml");
  const Rollout plain = simulate(*e, "plain");
  const Rollout filtered = simulate(*e, "filtered");
  EXPECT_EQ(plain.result.estimation.size(), 0u);
  EXPECT_EQ(filtered.result.estimation.size(), 1u);
  // The same sensor noise (seed 3) for both; the filtered PID acts on the estimate.
  EXPECT_EQ(plain.result.total_cost, 34.286268319250993);
  EXPECT_EQ(filtered.result.total_cost, 33.897095623963139);
  EXPECT_EQ(plain.trajectory.column("x_meas"), plain.trajectory.columns().size() - 1);
}

TEST(EstimatorLoop, StepsDoNotAllocate) {
  const auto e = Experiment::parse(first_order("{std_dev: 0.05, delay: 1}"), "alloc.yaml");
  ClosedLoop loop(e->plant(), e->loop(), e->integrator(), e->create_controller("filtered"));
  loop.set_estimator(e->create_estimator("filtered"), e->estimator_measurements());
  const Scenario& scenario = e->scenario("step");
  loop.begin_sub_episode(scenario, 0, 1, true);
  for (int k = 0; k < 3; ++k)
    loop.act(loop.observe());
  std::size_t allocations = 0;
  {
    const gs::testing::CountAllocations count;
    for (int k = 0; k < 10; ++k)
      loop.act(loop.observe());
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0u);
}

TEST(EstimatorLoop, AScenarioMeasuringOtherStatesIsRefused) {
  const std::string text = std::string("include: ") + GAINSCHED_SOURCE_DIR +
                           "/examples/cstr_paper/setpoint_tracking.yaml\nplugin_paths: [\"" +
                           GAINSCHED_PLUGIN_DIR +
                           "\"]\nname: refused\nloop: {measurements: {Cb: {}, T: {}, V: {}}}\n"
                           "scenarios: {test: {measurements: {V: null}}}\n"
                           "controllers: {nmpc: {estimator: {plugin: ekf, settings: "
                           "{observability: warn}}}}\n";
  try {
    load(text, "refused");
    FAIL() << "loaded";
  } catch (const ConfigError& error) {
    const std::string expected =
        "/refused.yaml:5:34: scenarios.test.measurements: scenario 'test', sub-episode 0 "
        "measures Cb, T, but controller 'nmpc' has an estimator (ekf) built on the loop's "
        "sensors, which measure Cb, T, V: an estimator is told once what is measured, so a "
        "scenario may change a sensor's noise, delay or period, not which states are measured";
    EXPECT_TRUE(std::string(error.what()).ends_with(expected)) << error.what();
  }
}

TEST(EstimatorLoop, AControllerWithAnEstimatorMayReadUnmeasuredStates) {
  const std::string text = std::string("include: ") + GAINSCHED_SOURCE_DIR +
                           "/examples/cstr_paper/setpoint_tracking.yaml\nplugin_paths: [\"" +
                           GAINSCHED_PLUGIN_DIR +
                           "\"]\nname: accepted\nloop: {measurements: {Cb: {}, T: {}}}\n"
                           "controllers: {cirl: &ekf {estimator: {plugin: ekf, settings: "
                           "{observability: warn}}}, static_pid: *ekf, pure_rl: *ekf, nmpc: *ekf, "
                           "nmpc_preview: *ekf}\n";
  const auto e = load(text, "accepted");
  EXPECT_TRUE(e->create_estimator("cirl"));
  EXPECT_TRUE(e->create_estimator("nmpc"));
}

}  // namespace
}  // namespace gs
