// nmpc's model integrator chosen from the plant (gainsched/integrator_choice.hpp), and the
// steady-state target with its terminal cost on the Van de Vusse reactor (docs/mpc.md), and a
// held input in mode: real_time there.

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
  double cost = 0.0;
};

Rollout roll_out(const Experiment& experiment, const std::string& controller,
                 const std::string& scenario) {
  ClosedLoop loop(experiment.plant(), experiment.loop(), experiment.integrator(),
                  experiment.create_controller(controller));
  Rollout rollout{Trajectory(loop.trajectory_columns()), {}};
  rollout.cost = loop.run(experiment.scenario(scenario), 0, false, &rollout.record).total_cost;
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
  chosen_rti: {plugin: nmpc, settings: {horizon: 3, mode: real_time}}
  forced_rti: {plugin: nmpc, settings: {horizon: 3, mode: real_time, integrator: {method: dp45, max_steps: 100000}}}
)";
}

// The stiff experiment's `controller` on its step: it reports `method` and no failed solve.
Rollout expect_model_integrator(const Experiment& experiment, const std::string& controller,
                                const std::string& method) {
  Rollout rollout = roll_out(experiment, controller, "step");
  EXPECT_EQ(rollout.statistics.at("model_integrator"), method) << controller;
  EXPECT_EQ(rollout.statistics.at("failures"), 0) << controller;
  return rollout;
}

TEST(NmpcModelIntegrator, TheStiffPlantGetsBdfAndAForcedChoiceIsHonoured) {
  const auto experiment = Experiment::parse(stiff_experiment("dp45"), "stiff.yaml");
  const Rollout chosen = expect_model_integrator(*experiment, "chosen", "cvode_bdf");
  const Rollout forced = expect_model_integrator(*experiment, "forced", "dp45");
  // Both predict the same plant to their tolerances: the same first moves, to the solver's.
  const std::size_t u = chosen.record.column("u");
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_NEAR(chosen.record.at(k, u), forced.record.at(k, u), 1e-5) << k;
}

TEST(NmpcModelIntegrator, TheRealTimeModeReportsItsChoiceToo) {
  const auto experiment = Experiment::parse(stiff_experiment("dp45"), "stiff.yaml");
  expect_model_integrator(*experiment, "chosen_rti", "cvode_bdf");
  expect_model_integrator(*experiment, "forced_rti", "dp45");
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
// reachable on both branches of the steady-state map (FV = 7.115 on the rising one, 26.365 on
// the falling one; the maximum is at FV = 14.7434). N = 20 intervals of 0.005 h, the default
// Hessian (auto). `target`: the default target_branch (best), whose horizon cost chooses the
// falling branch; `nearest`: the branch the plant starts on (the rising one); `free`: no
// terminal cost (terminal_cost: none, the default); `free_rti`: the same in mode: real_time.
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
  free: {plugin: nmpc, settings: {horizon: 20, held_inputs: {QK: -1113.5}}}
  free_rti: {plugin: nmpc, settings: {horizon: 20, mode: real_time, held_inputs: {QK: -1113.5}}}
  target: {plugin: nmpc, settings: {horizon: 20, terminal_cost: lqr, held_inputs: {QK: -1113.5}}}
  nearest:
    plugin: nmpc
    settings: {horizon: 20, terminal_cost: lqr, target_branch: nearest, held_inputs: {QK: -1113.5}}
)";
}

constexpr double kFoldDilution = 14.7434;

// The steps whose FV is above the maximum.
std::size_t steps_above_the_maximum(const Trajectory& record) {
  const std::size_t fv = record.column("FV");
  std::size_t above = 0;
  for (std::size_t k = 0; k < record.rows(); ++k)
    above += record.at(k, fv) > kFoldDilution ? 1 : 0;
  return above;
}

TEST(NmpcTerminalCost, WithTheNearestTargetHorizon20StaysOnTheSetpointsSideOfTheMaximum) {
  const auto experiment = Experiment::parse(van_de_vusse_experiment(), "vdv.yaml");
  const Rollout nearest = roll_out(*experiment, "nearest", "step");
  EXPECT_EQ(steps_above_the_maximum(nearest.record), 0u);
  const std::size_t qk = nearest.record.column("QK");
  for (std::size_t k = 0; k < nearest.record.rows(); ++k)
    EXPECT_EQ(nearest.record.at(k, qk), -1113.5) << k;
  EXPECT_NEAR(nearest.record.at(15, nearest.record.column("FV")), 8.1830, 1e-4);
  EXPECT_NEAR(nearest.cost, 32.99856163, 1e-6);
  EXPECT_EQ(nearest.statistics.at("targets"), 1);
  EXPECT_EQ(nearest.statistics.at("target_unreachable"), 0);
  EXPECT_EQ(nearest.statistics.at("terminal_weight_fallback"), 0);
  EXPECT_EQ(nearest.statistics.at("failures"), 0);
  EXPECT_EQ(nearest.statistics.at("target_branches"), nlohmann::json::array({1.0}));
}

TEST(NmpcTerminalCost, WithoutItHorizon20CrossesTheMaximum) {
  const auto experiment = Experiment::parse(van_de_vusse_experiment(), "vdv.yaml");
  const Rollout free = roll_out(*experiment, "free", "step");
  // From the first move on: FV = 32.42, then 21.7 to 24.1.
  EXPECT_EQ(steps_above_the_maximum(free.record), 16u);
  EXPECT_NEAR(free.cost, 0.8676414489, 1e-6);
  EXPECT_FALSE(free.statistics.contains("targets"));
}

TEST(NmpcTerminalCost, TheBestBranchIsTheFallingOneAndTheLoopStaysOnIt) {
  const auto experiment = Experiment::parse(van_de_vusse_experiment(), "vdv.yaml");
  const Rollout target = roll_out(*experiment, "target", "step");
  // Two steady states meet 1.0; the falling one's horizon cost is the lower, and the loop is on
  // its side from the first move on, as without a terminal cost, at nearly the same cost.
  EXPECT_EQ(target.statistics.at("target_branches"), nlohmann::json::array({2.0}));
  EXPECT_EQ(steps_above_the_maximum(target.record), 16u);
  EXPECT_NEAR(target.cost, 0.8681381524, 1e-6);
  EXPECT_EQ(target.statistics.at("target_unreachable"), 0);
  EXPECT_EQ(target.statistics.at("failures"), 0);
}

TEST(NmpcRealTimeHeldInput, HoldsQkInEveryStepAtNearlyTheConvergedCost) {
  const auto experiment = Experiment::parse(van_de_vusse_experiment(), "vdv.yaml");
  const Rollout rti = roll_out(*experiment, "free_rti", "step");
  const std::size_t qk = rti.record.column("QK");
  for (std::size_t k = 0; k < rti.record.rows(); ++k)
    EXPECT_EQ(rti.record.at(k, qk), -1113.5) << k;
  // As the converged loop (WithoutItHorizon20CrossesTheMaximum): on the falling branch from the
  // first move on, at its cost 0.8676414489 to 1e-6 (measured: all ten digits). With QK free the
  // real-time loop moves it and costs 1.767.
  EXPECT_EQ(steps_above_the_maximum(rti.record), 16u);
  EXPECT_NEAR(rti.cost, 0.8676414489, 1e-6);
  EXPECT_EQ(rti.statistics.at("failures"), 0);
  EXPECT_EQ(rti.statistics.at("preparation_failures"), 0);
}

TEST(NmpcRealTimeHeldInput, HoldsAValueOtherThanTheInputsBefore) {
  // QK starts at its nominal -1113.5: the held -2000 is in the plan's guess and bounds from the
  // first step on, so that even the first applied input is it.
  std::string text = van_de_vusse_experiment();
  const std::string from = "mode: real_time, held_inputs: {QK: -1113.5}";
  text.replace(text.find(from), from.size(), "mode: real_time, held_inputs: {QK: -2000}");
  const auto experiment = Experiment::parse(text, "vdv.yaml");
  const Rollout rti = roll_out(*experiment, "free_rti", "step");
  const std::size_t qk = rti.record.column("QK");
  for (std::size_t k = 0; k < rti.record.rows(); ++k)
    EXPECT_EQ(rti.record.at(k, qk), -2000.0) << k;
  EXPECT_NEAR(rti.cost, 0.8676939439, 1e-6);
  EXPECT_EQ(rti.statistics.at("failures"), 0);
}

TEST(NmpcRealTimeHeldInput, TheTerminalCostIsStillRefused) {
  std::string text = van_de_vusse_experiment();
  const std::string from = "mode: real_time,";
  text.replace(text.find(from), from.size(), "mode: real_time, terminal_cost: lqr,");
  try {
    Experiment::parse(text, "bad.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not a setting of mode: real_time yet"), std::string::npos)
        << e.what();
  }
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
