// The loop simulates each sub-episode's own plant (SubEpisode::parameters) and draws a sampled
// scenario's once per rollout from the rollout's seed: a scenario's value is the same plant as
// that value in plant.parameters, bit for bit, and a rollout's draws do not depend on what the
// loop ran before, on which thread, or how the rollout was stepped.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/rollouts.hpp"

namespace gs {
namespace {

std::unique_ptr<Experiment> experiment(const std::string& plant_parameters,
                                       const std::string& scenario_parameters) {
  return Experiment::parse(std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: )" +
                               plant_parameters + R"(}
loop: {dt: 0.1, controlled: [x], cost: {setpoint_error: {x: 1}, input_change: {u: 0.1}}}
scenarios:
  varied:
    parameters: )" + scenario_parameters +
                               R"(
    sub_episodes:
      - {steps: 8, setpoints: {x: 1}}
      - {steps: 6, setpoints: {x: -1}, initial_state: {x: 0.5}}
  plain: {steps: 8, setpoints: {x: 2}}
controllers:
  pid: {plugin: pid, settings: {loops: [{measured: x, input: u, kp: 2, tau_i: 0.5, tau_d: 0}]}}
)",
                           "p.yaml");
}

// The columns every experiment has (full: with the scenario's, such as `param_<name>`).
Trajectory record(const Experiment& e, const std::string& scenario, bool full = false) {
  ClosedLoop loop(e.plant(), e.loop(), e.integrator(), e.create_controller("pid"));
  const Scenario& s = e.scenario(scenario);
  Trajectory out(full ? loop.trajectory_columns(s) : loop.trajectory_columns());
  loop.run(s, 3, false, &out);
  return out;
}

void expect_same(const Trajectory& a, const Trajectory& b) {
  ASSERT_EQ(a.columns(), b.columns());
  ASSERT_EQ(a.values().size(), b.values().size());
  for (std::size_t i = 0; i < a.values().size(); ++i)
    ASSERT_EQ(a.values()[i], b.values()[i]) << "value " << i;
}

TEST(ScenarioParameters, AScenarioValueIsThatValueInPlantParameters) {
  const auto nominal = experiment("{}", "{}");
  const auto scenario_level = experiment("{}", "{tau: 0.8, K: 1.5}");
  const auto plant_level = experiment("{tau: 0.8, K: 1.5}", "{}");
  expect_same(record(*scenario_level, "varied"), record(*plant_level, "varied"));
  // The other scenario keeps the nominal plant.
  expect_same(record(*scenario_level, "plain"), record(*nominal, "plain"));
  // The full record ends with the simulated plant's values of what the scenario varies.
  const Trajectory full = record(*scenario_level, "varied", true);
  ASSERT_EQ(full.columns().size(), record(*nominal, "varied").columns().size() + 2);
  EXPECT_EQ(full.columns()[full.columns().size() - 2], "param_K");
  EXPECT_EQ(full.at(0, full.column("param_K")), 1.5);
  EXPECT_EQ(full.at(full.rows() - 1, full.column("param_tau")), 0.8);
  EXPECT_EQ(record(*nominal, "varied", true).columns(), record(*nominal, "varied").columns());
  // And the value does change the plant.
  EXPECT_NE(record(*scenario_level, "varied").values(), record(*nominal, "varied").values());
}

TEST(ScenarioParameters, ARolloutDrawsItsPlantFromItsSeedAlone) {
  const auto e = experiment("{}", "{tau: {uniform: {low: 0.3, high: 0.9}}, K: {relative: 0.2}}");
  const Scenario& varied = e->scenario("varied");
  const Scenario& plain = e->scenario("plain");
  const auto loop_for = [&] {
    return std::make_unique<ClosedLoop>(e->plant(), e->loop(), e->integrator(),
                                        e->create_controller("pid"));
  };
  // One loop, four rollouts in order.
  auto serial = loop_for();
  const Rollouts one = run_rollouts(*serial, varied, 11, 4, false);
  ASSERT_EQ(one.drawn_parameters.size(), 4u);
  for (const auto& drawn : one.drawn_parameters) {
    ASSERT_EQ(drawn.size(), 2u);
    EXPECT_GE(drawn[0], 0.3);
    EXPECT_LT(drawn[0], 0.9);
  }
  EXPECT_NE(one.drawn_parameters[0], one.drawn_parameters[1]);
  // Two threads, each with its own loop, one running the other scenario first.
  std::vector<EpisodeResult> threaded(4);
  std::vector<std::unique_ptr<ClosedLoop>> loops;
  loops.push_back(loop_for());
  loops.push_back(loop_for());
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      ClosedLoop& loop = *loops[t];
      if (t == 1)
        loop.run(plain, 99, false);
      for (std::size_t rep = t; rep < 4; rep += 2)
        threaded[rep] = loop.run(varied, derive_seed(11, {rep}), false);
    });
  }
  for (auto& thread : threads)
    thread.join();
  for (std::size_t rep = 0; rep < 4; ++rep) {
    EXPECT_EQ(threaded[rep].drawn_parameters, one.drawn_parameters[rep]) << rep;
    EXPECT_EQ(-threaded[rep].total_cost, one.rewards[rep]) << rep;
  }
  // The stepping API draws the same plant at sub-episode 0 and holds it in sub-episode 1.
  auto stepped = loop_for();
  stepped->begin_sub_episode(varied, 0, derive_seed(11, {2}), false);
  EXPECT_EQ(
      std::vector<double>(stepped->drawn_parameters().begin(), stepped->drawn_parameters().end()),
      one.drawn_parameters[2]);
  EXPECT_EQ(stepped->plant_parameters()[1], one.drawn_parameters[2][0]);
  stepped->begin_sub_episode(varied, 1, derive_seed(11, {2}), false);
  EXPECT_EQ(stepped->plant_parameters()[0], one.drawn_parameters[2][1]);
  EXPECT_EQ(stepped->plant_parameters()[1], one.drawn_parameters[2][0]);
  // The plain scenario samples nothing and simulates the nominal plant.
  serial->begin_sub_episode(plain, 0, 5, false);
  EXPECT_TRUE(serial->drawn_parameters().empty());
  EXPECT_EQ(serial->plant_parameters()[1], 0.5);
}

TEST(ScenarioParameters, ADrawnPlantIsThatPlantFixed) {
  const auto sampled = experiment("{}", "{tau: {normal: {mean: 0.6, std: 0.1}}}");
  ClosedLoop loop(sampled->plant(), sampled->loop(), sampled->integrator(),
                  sampled->create_controller("pid"));
  const EpisodeResult result = loop.run(sampled->scenario("varied"), 21, false);
  ASSERT_EQ(result.drawn_parameters.size(), 1u);
  const auto fixed = experiment("{}", fmt::format("{{tau: {}}}", result.drawn_parameters[0]));
  ClosedLoop fixed_loop(fixed->plant(), fixed->loop(), fixed->integrator(),
                        fixed->create_controller("pid"));
  EXPECT_EQ(fixed_loop.run(fixed->scenario("varied"), 21, false).total_cost, result.total_cost);
}

}  // namespace
}  // namespace gs
