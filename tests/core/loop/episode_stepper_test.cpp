// EpisodeStepper against ClosedLoop::run: the same experiment stepped from outside with the
// actions its own controllers take gives the same trajectory, bit for bit; and its observation
// after the last step is the final state's, what the scenario one step longer shows there.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/episode_stepper.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<Experiment> paper(const std::string& file) {
  return Experiment::load(std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/" + file);
}

Trajectory run(const Experiment& experiment, const std::string& controller,
               const std::string& scenario, std::uint64_t seed, bool noise) {
  ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(),
                  experiment.create_controller(controller));
  Trajectory trajectory(loop.trajectory_columns());
  loop.run(experiment.scenario(scenario), seed, noise, &trajectory);
  return trajectory;
}

// Steps `stepper` with row r's values of `columns` of `source` as the action of step r; the
// episode ends with the last row unless the stepper's scenario is longer than the source's.
void replay(EpisodeStepper& stepper, const Trajectory& source,
            const std::vector<std::string>& columns, std::uint64_t seed,
            bool ends_with_the_last_row = true) {
  stepper.reset(seed);
  std::vector<double> action(columns.size());
  for (std::size_t row = 0; row < source.rows(); ++row) {
    for (std::size_t i = 0; i < columns.size(); ++i)
      action[i] = source.at(row, source.column(columns[i]));
    const auto result = stepper.step(action);
    EXPECT_EQ(result.terminated, ends_with_the_last_row && row + 1 == source.rows())
        << "row " << row;
    EXPECT_EQ(result.cost, source.at(row, source.column("cost"))) << "row " << row;
  }
}

TEST(EpisodeStepper, CirlActionsAsPidGainsReproduceTheClosedLoop) {
  const auto experiment = paper("cirl_disturbance.yaml");
  const Trajectory cpp = run(*experiment, "cirl_dist", "test_disturbance", 9, true);
  auto agent =
      std::make_shared<const AgentInterface>(*experiment, ActionMode::pid_gains, "cirl_dist");
  EXPECT_EQ(agent->observation_size(), 15u);
  EXPECT_THAT(agent->action_names(), ::testing::ElementsAre("kp_Cb", "tau_i_Cb", "tau_d_Cb", "kp_V",
                                                            "tau_i_V", "tau_d_V"));
  EpisodeStepper stepper(*experiment, agent, "test_disturbance", true, true);
  replay(stepper, cpp, {"a0", "a1", "a2", "a3", "a4", "a5"}, 9);
  EXPECT_EQ(stepper.trajectory().columns(), cpp.columns());
  EXPECT_EQ(stepper.trajectory().values(), cpp.values());
}

TEST(EpisodeStepper, PlantInputsAsActionsReproduceAPidRun) {
  const auto experiment = paper("static_pid.yaml");
  const Trajectory cpp = run(*experiment, "static_pid", "test", 0, false);
  auto agent = std::make_shared<const AgentInterface>(*experiment, ActionMode::inputs, "");
  EXPECT_THAT(agent->observation_names(),
              ::testing::ElementsAre("Ca", "Cb", "Cc", "T", "V", "Cb_sp", "V_sp"));
  EpisodeStepper stepper(*experiment, agent, "test", false, true);
  replay(stepper, cpp, {"Tc", "Fin"}, 0);
  for (const char* column : {"Ca", "Cb", "Cc", "T", "V", "Tc", "Fin", "cost"}) {
    const std::size_t a = cpp.column(column);
    const std::size_t b = stepper.trajectory().column(column);
    for (std::size_t row = 0; row < cpp.rows(); ++row)
      ASSERT_EQ(stepper.trajectory().at(row, b), cpp.at(row, a)) << column << " row " << row;
  }
}

// The paper's disturbance test with one step more: what a controller sees at step 119 of it is
// what the 119-step scenario's terminal observation must be (the same schedules, the same noise).
std::unique_ptr<Experiment> paper_with_a_longer_test() {
  const std::string text = R"(name: longer
preset: paper
scenarios:
  longer:
    steps: 120
    setpoints: {Cb: 0.4, V: 100}
    disturbances: {Caf: {steps: [0, 71], values: [1.0, 1.75]}}
controllers:
  cirl_dist:
    plugin: cirl
    settings: {policy: policies/cirl_dist0.json}
)";
  return Experiment::parse(text,
                           std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/longer.yaml");
}

std::vector<double> copied(std::span<const double> values) {
  return {values.begin(), values.end()};
}

// The terminal observation of "test_disturbance" against the observation after as many steps of
// "longer", in `mode` with controller `like`'s observation, for the actions `columns` of `cpp`.
void expect_terminal_observation_of_the_final_state(ActionMode mode, const std::string& like,
                                                    const std::vector<std::string>& columns) {
  const auto experiment = paper("cirl_disturbance.yaml");
  const auto longer = paper_with_a_longer_test();
  const Trajectory cpp = run(*experiment, "cirl_dist", "test_disturbance", 4, true);
  EpisodeStepper stepper(*experiment,
                         std::make_shared<const AgentInterface>(*experiment, mode, like),
                         "test_disturbance", true, true);
  EpisodeStepper twin(*longer, std::make_shared<const AgentInterface>(*longer, mode, like),
                      "longer", true);
  replay(stepper, cpp, columns, 4);
  replay(twin, cpp, columns, 4, false);
  EXPECT_EQ(copied(stepper.observation()), copied(twin.observation()));
  EXPECT_EQ(copied(stepper.state()), copied(twin.state()));
  // The whole episode stays a run's, to the bit (the signals are the agent's own).
  const Trajectory& stepped = stepper.trajectory();
  for (const auto& column : stepped.columns()) {
    if (std::find(cpp.columns().begin(), cpp.columns().end(), column) == cpp.columns().end())
      continue;
    for (std::size_t row = 0; row < cpp.rows(); ++row)
      ASSERT_EQ(stepped.at(row, stepped.column(column)), cpp.at(row, cpp.column(column)))
          << column << " row " << row;
  }
}

TEST(EpisodeStepper, TerminalObservationIsTheFinalStatesAsPidGains) {
  expect_terminal_observation_of_the_final_state(ActionMode::pid_gains, "cirl_dist",
                                                 {"a0", "a1", "a2", "a3", "a4", "a5"});
}

TEST(EpisodeStepper, TerminalObservationIsTheFinalStatesAsInputs) {
  expect_terminal_observation_of_the_final_state(ActionMode::inputs, "cirl_dist", {"Tc", "Fin"});
}

// Without features the observation is every measured state, then every setpoint: the last row's
// states (the noise enters the state in the paper's loop) and its setpoints.
TEST(EpisodeStepper, TerminalObservationWithoutFeaturesIsTheLastRowsStatesAndSetpoints) {
  const auto experiment = paper("cirl_disturbance.yaml");
  const Trajectory cpp = run(*experiment, "cirl_dist", "test_disturbance", 6, true);
  auto agent = std::make_shared<const AgentInterface>(*experiment, ActionMode::inputs, "");
  EpisodeStepper stepper(*experiment, agent, "test_disturbance", true, true);
  replay(stepper, cpp, {"Tc", "Fin"}, 6);
  std::vector<double> expected;
  for (const char* column : {"Ca", "Cb", "Cc", "T", "V", "Cb_sp", "V_sp"})
    expected.push_back(cpp.at(cpp.rows() - 1, cpp.column(column)));
  EXPECT_EQ(copied(stepper.observation()), expected);
}

TEST(EpisodeStepper, RefusesBadActionsAndSteppingOutsideAnEpisode) {
  const auto experiment = paper("static_pid.yaml");
  auto agent = std::make_shared<const AgentInterface>(*experiment, ActionMode::inputs, "");
  EpisodeStepper stepper(*experiment, agent, "test", false);
  const std::vector<double> good{302.0, 100.0};
  try {
    stepper.step(good);
    FAIL() << "stepped before reset()";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("step() before reset()"));
  }
  stepper.reset(0);
  const std::vector<double> short_action{302.0};
  try {
    stepper.step(short_action);
    FAIL() << "took 1 value for 2 inputs";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "an action has 2 values (Tc, Fin), not 1");
  }
  const std::vector<double> nan_action{302.0, std::nan("")};
  try {
    stepper.step(nan_action);
    FAIL() << "took a NaN";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "action 1 (Fin) is nan: expected a finite number");
  }
  EXPECT_EQ(stepper.steps_taken(), 0u);
}

TEST(EpisodeStepper, PidGainsNeedAControllerWithLoops) {
  const auto experiment = paper("static_pid.yaml");
  try {
    AgentInterface agent(*experiment, ActionMode::pid_gains, "");
    FAIL() << "PID gains without loops";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("actions as PID gains need a controller"));
  }
  EXPECT_THROW(parse_action_mode("gains"), ConfigError);
  EXPECT_EQ(parse_action_mode("pid_gains"), ActionMode::pid_gains);
}

}  // namespace
}  // namespace gs
