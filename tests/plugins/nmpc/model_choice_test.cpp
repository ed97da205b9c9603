// nmpc's model integrator chosen from the plant (gainsched/integrator_choice.hpp), and the
// steady-state target with its terminal cost on the Van de Vusse reactor (docs/mpc.md).

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <thread>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

struct Rollout {
  Trajectory record;
  nlohmann::json statistics;
};

Rollout roll_out(const Experiment& experiment, const std::string& controller,
                 const std::string& scenario) {
  ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(),
                  experiment.create_controller(controller));
  Rollout rollout{Trajectory(loop.trajectory_columns()), {}};
  loop.run(experiment.scenario(scenario), 0, false, &rollout.record);
  rollout.statistics = loop.controller().statistics();
  return rollout;
}

// The stiff test plant (tests/support/plugins/stiff_plant.cpp: rates 1e4 and 1 1/s) at dt = 0.1.
std::string stiff_experiment(const std::string& loop_method) {
  return std::string("plugin_paths: [\"") + GAINSCHED_TEST_PLUGIN_DIR + R"("]
plant: {plugin: stiff}
integrator: {method: )" +
         loop_method +
         R"(, rtol: 1.0e-8, atol: 1.0e-10, max_steps: 100000}
loop:
  dt: 0.1
  controlled: [slow]
  cost: {setpoint_error: {slow: 1.0}, input_change: {u: 0.01}}
scenarios:
  step: {steps: 2, setpoints: {slow: 0.5}}
controllers:
  chosen: {plugin: nmpc, settings: {horizon: 3, hessian: gauss_newton}}
  forced: {plugin: nmpc, settings: {horizon: 3, hessian: gauss_newton, integrator: {method: dp45, max_steps: 100000}}}
)";
}

TEST(NmpcModelIntegrator, TheStiffPlantGetsBdfAndAForcedChoiceIsHonoured) {
  const auto experiment = Experiment::parse(stiff_experiment("dp45"), "stiff.yaml");
  const Rollout chosen = roll_out(*experiment, "chosen", "step");
  EXPECT_EQ(chosen.statistics.at("model_integrator"), "cvode_bdf");
  EXPECT_EQ(chosen.statistics.at("failures"), 0);
  const Rollout forced = roll_out(*experiment, "forced", "step");
  EXPECT_EQ(forced.statistics.at("model_integrator"), "dp45");
  EXPECT_EQ(forced.statistics.at("failures"), 0);
  // Both predict the same plant to their tolerances: the same first moves, to the solver's.
  const std::size_t u = chosen.record.column("u");
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_NEAR(chosen.record.at(k, u), forced.record.at(k, u), 1e-5) << k;
}

TEST(NmpcModelIntegrator, TheChoiceGivesTheSerialTrajectoryOnTwoThreads) {
  const auto experiment = Experiment::parse(stiff_experiment("dp45"), "stiff.yaml");
  const Rollout serial = roll_out(*experiment, "chosen", "step");
  Rollout parallel[2];
  std::thread first([&] { parallel[0] = roll_out(*experiment, "chosen", "step"); });
  std::thread second([&] { parallel[1] = roll_out(*experiment, "chosen", "step"); });
  first.join();
  second.join();
  for (const auto& rollout : parallel) {
    EXPECT_EQ(rollout.record.values(), serial.record.values());
    EXPECT_EQ(rollout.statistics.at("model_integrator"), "cvode_bdf");
  }
}

std::string cstr_experiment(const std::string& loop_integrator) {
  return "preset: paper\nintegrator: " + loop_integrator + R"(
scenarios:
  short: {steps: 3, setpoints: {Cb: 0.2, V: 100}}
controllers:
  mpc: {plugin: nmpc, settings: {horizon: 5}}
)";
}

TEST(NmpcModelIntegrator, ThePaperCstrGetsAnExplicitPairWhateverTheLoopUses) {
  // The loop's own explicit method is kept ...
  const auto dp45 =
      Experiment::parse(cstr_experiment("{method: dp45, rtol: 1.5e-8, atol: 1.5e-8}"), "cstr.yaml");
  EXPECT_EQ(roll_out(*dp45, "mpc", "short").statistics.at("model_integrator"), "dp45");
  // ... and a loop on BDF does not make the model's BDF.
  const auto bdf = Experiment::parse(cstr_experiment("{method: cvode_bdf}"), "cstr.yaml");
  EXPECT_EQ(roll_out(*bdf, "mpc", "short").statistics.at("model_integrator"), "dp45");
}

// The horizon case of issue 29: the Van de Vusse reactor from its operating point at FV = 14.19
// 1/h, cB held by FV alone (QK at its nominal value, as the example's PI), setpoint 1.0 mol/L,
// reachable on both branches of the steady-state map (FV = 8.76 on the rising one, about 26 on
// the falling one; the maximum is at FV = 14.7434). N = 20 intervals of 0.005 h. The exact
// Hessian, as the example: with the default `hessian: auto` (Gauss-Newton first) the loop with
// the target crosses the maximum here (FV up to 32 1/h; docs/mpc.md#the-hessian).
std::string van_de_vusse_experiment() {
  return R"(
plant: {plugin: van_de_vusse}
integrator: {method: dp45, rtol: 1.0e-8, atol: 1.0e-8}
loop:
  dt: 0.005
  controlled: [cB]
  cost: {setpoint_error: {cB: 100.0}, input_change: {FV: 1.0e-4}}
scenarios:
  step: {steps: 16, setpoints: {cB: 1.0}}
controllers:
  free: {plugin: nmpc, settings: {horizon: 20, hessian: exact, held_inputs: {QK: -1113.5}}}
  target:
    plugin: nmpc
    settings: {horizon: 20, hessian: exact, terminal_cost: lqr, held_inputs: {QK: -1113.5}}
)";
}

constexpr double kFoldDilution = 14.7434;

TEST(NmpcTerminalCost, WithTheTargetHorizon20StaysOnTheSetpointsSideOfTheMaximum) {
  const auto experiment = Experiment::parse(van_de_vusse_experiment(), "vdv.yaml");
  const Rollout target = roll_out(*experiment, "target", "step");
  const std::size_t fv = target.record.column("FV");
  const std::size_t qk = target.record.column("QK");
  for (std::size_t k = 0; k < target.record.rows(); ++k) {
    EXPECT_LT(target.record.at(k, fv), kFoldDilution) << k;
    EXPECT_EQ(target.record.at(k, qk), -1113.5) << k;
  }
  EXPECT_EQ(target.statistics.at("targets"), 1);
  EXPECT_EQ(target.statistics.at("target_unreachable"), 0);
  EXPECT_EQ(target.statistics.at("terminal_weight_fallback"), 0);
  EXPECT_EQ(target.statistics.at("failures"), 0);
}

TEST(NmpcTerminalCost, WithoutItHorizon20CrossesTheMaximum) {
  const auto experiment = Experiment::parse(van_de_vusse_experiment(), "vdv.yaml");
  const Rollout free = roll_out(*experiment, "free", "step");
  const std::size_t fv = free.record.column("FV");
  const std::size_t last = free.record.rows() - 1;
  EXPECT_GT(free.record.at(last, fv), kFoldDilution);
  EXPECT_FALSE(free.statistics.contains("targets"));
}

TEST(NmpcTerminalCost, RefusesAnUnknownTerminalCostAndAHeldInputOutsideItsBounds) {
  std::string text = van_de_vusse_experiment();
  const auto replace = [&](const std::string& from, const std::string& to) {
    std::string changed = text;
    changed.replace(changed.find(from), from.size(), to);
    return changed;
  };
  try {
    Experiment::parse(replace("terminal_cost: lqr", "terminal_cost: riccati"), "bad.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("none, lqr or a weight >= 0"), std::string::npos)
        << e.what();
  }
  try {
    Experiment::parse(replace("held_inputs: {QK: -1113.5}}", "held_inputs: {QK: 10}}"), "bad.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("within the input's bounds [-9000, 0]"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gs
