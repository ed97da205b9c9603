// nmpc plans with the nominal model (plant.parameters) while the loop simulates a scenario's own
// plant (`parameters:`): on a mismatched plant it moves otherwise than on the matched one, and
// given the true values in its settings it is, bit for bit, the nmpc of an experiment whose
// plant.parameters are those values. The statistics say which model it used.

#include <gtest/gtest.h>

#include <string>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"

namespace gs {
namespace {

std::unique_ptr<Experiment> experiment(const std::string& plant_parameters) {
  return Experiment::parse(std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: )" +
                               plant_parameters + R"(}
integrator: {method: dopri5, rtol: 1.0e-10, atol: 1.0e-10}
loop:
  dt: 0.1
  controlled: [x]
  cost: {setpoint_error: {x: 1.0}, input_change: {u: 0.01}}
scenarios:
  matched: {steps: 6, setpoints: {x: 1}}
  slow: {steps: 6, setpoints: {x: 1}, parameters: {tau: 0.8, K: 1.5}}
controllers:
  mpc: {plugin: nmpc, settings: {horizon: 5}}
  told: {plugin: nmpc, settings: {horizon: 5, parameters: {tau: 0.8, K: 1.5}}}
)",
                           "mpc.yaml");
}

struct Rollout {
  Trajectory record;
  nlohmann::json statistics;
};

Rollout roll_out(const Experiment& e, const std::string& controller, const std::string& scenario) {
  ClosedLoop loop(e.plant(), e.loop(), e.integrator(), e.create_controller(controller));
  Rollout out{Trajectory(loop.trajectory_columns()), {}};
  loop.run(e.scenario(scenario), 0, false, &out.record);
  out.statistics = loop.controller().statistics();
  return out;
}

TEST(NmpcNominalModel, PlansWithTheNominalModelOnTheScenariosPlant) {
  const auto nominal = experiment("{K: 2.0, tau: 0.5}");
  const auto truth = experiment("{K: 1.5, tau: 0.8}");
  const Rollout matched = roll_out(*nominal, "mpc", "matched");
  const Rollout mismatched = roll_out(*nominal, "mpc", "slow");
  const Rollout told = roll_out(*nominal, "told", "slow");
  const Rollout reference = roll_out(*truth, "mpc", "matched");
  EXPECT_NE(mismatched.record.values(), matched.record.values());
  EXPECT_NE(mismatched.record.values(), told.record.values());
  // The same model and the same plant: the same rollout, bit for bit.
  ASSERT_EQ(told.record.values().size(), reference.record.values().size());
  for (std::size_t i = 0; i < told.record.values().size(); ++i)
    ASSERT_EQ(told.record.values()[i], reference.record.values()[i]) << "value " << i;
  EXPECT_EQ(mismatched.statistics["model"], "nominal");
  EXPECT_EQ(told.statistics["model"], "parameters: tau, K");
}

}  // namespace
}  // namespace gs
