// EpisodeStepper against ClosedLoop::run: the same experiment stepped from outside with the
// actions its own controllers take gives the same trajectory, bit for bit.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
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

// Steps `stepper` with row r's values of `columns` of `source` as the action of step r.
void replay(EpisodeStepper& stepper, const Trajectory& source,
            const std::vector<std::string>& columns, std::uint64_t seed) {
  stepper.reset(seed);
  std::vector<double> action(columns.size());
  for (std::size_t row = 0; row < source.rows(); ++row) {
    for (std::size_t i = 0; i < columns.size(); ++i)
      action[i] = source.at(row, source.column(columns[i]));
    const auto result = stepper.step(action);
    EXPECT_EQ(result.terminated, row + 1 == source.rows()) << "row " << row;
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
