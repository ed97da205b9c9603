// `gainsched analyze optimal`: the bound's inputs, replayed through `simulate` by the open_loop
// controller, give the reported cost; and no controller does better than the bound.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class OptimalBoundTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = gs::testing::fresh_test_folder("optimal"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  static testing::CommandResult cli(const std::string& arguments) {
    return testing::run_shell(std::string(GAINSCHED_CLI) + " " + arguments);
  }
  static double total_cost(const fs::path& summary) {
    return nlohmann::json::parse(testing::read_text(summary))["total_cost"].get<double>();
  }
  // The bound of `scenario`, then a simulate of `replay_yaml`'s controller `replay` on it.
  void bound_and_replay(const std::string& experiment, const std::string& replay_yaml,
                        const std::string& scenario, double& bound, double& replayed) {
    const auto optimal = cli("analyze optimal " + experiment + " --scenario " + scenario +
                             " --out " + (dir_ / "bound").string());
    ASSERT_EQ(optimal.status, 0) << optimal.output;
    EXPECT_THAT(optimal.output, HasSubstr("optimal bound on " + scenario));
    const auto simulate = cli("simulate " + replay_yaml + " --controller replay --scenario " +
                              scenario + " --noise off --out " + (dir_ / "replay").string());
    ASSERT_EQ(simulate.status, 0) << simulate.output;
    bound = total_cost(dir_ / "bound" / "summary.json");
    replayed = total_cost(dir_ / "replay" / "summary.json");
  }
  fs::path dir_;
};

// The first two setpoint blocks of the paper's test scenario, 20 steps each: the full 119 steps
// cost 40 times the CPU (4.3 s against 0.11 s in Release) and docs/mpc.md runs them.
TEST_F(OptimalBoundTest, ThePaperCstrBoundReplayedThroughSimulateGivesItsCost) {
  const std::string head =
      "name: bound\npreset: paper\nsimulate: {scenario: short}\nscenarios:\n"
      "  short: {steps: 40, setpoints: {Cb: {blocks: [0.075, 0.45], block_steps: 20}, V: 100}}\n"
      "controllers:\n";
  // Any controller will do: the bound does not use it.
  const std::string experiment =
      write("bound.yaml",
            head + "  hold: {plugin: open_loop, settings: {inputs: {Tc: [302], Fin: [99]}}}\n");
  const std::string replay =
      write("replay.yaml",
            head + "  replay: {plugin: open_loop, settings: {inputs: bound/inputs.csv}}\n");
  double bound = 0.0;
  double replayed = 0.0;
  bound_and_replay(experiment, replay, "short", bound, replayed);
  EXPECT_NEAR(replayed, bound, 1e-8 * bound);
  // The static PID of examples/cstr_paper/setpoint_tracking.yaml costs 1.533417932 on this
  // scenario, noise off (simulate with the scenario added); the bound 0.7039897307.
  EXPECT_LT(bound, 1.533417932);
  EXPECT_GT(bound, 0.0);
}

TEST_F(OptimalBoundTest, SubEpisodesAndWarmUpAreReplayedToTheSameCostAndBeatAPid) {
  const std::string head = R"(name: bound_first_order
plant: {plugin: first_order}
integrator: {method: dp45, rtol: 1.0e-10, atol: 1.0e-10}
loop:
  dt: 0.1
  controlled: [x]
  cost: {setpoint_error: {x: 1.0}, input_change: {u: 0.05}}
  warmup: {steps: 3, inputs: {u: 0.5}}
scenarios:
  two:
    sub_episodes:
      - {steps: 30, setpoints: {x: {steps: [0, 10], values: [1, 12]}}}
      - {steps: 20, initial_state: {x: 2}, setpoints: {x: -3}, disturbances: {d: 0.5}}
controllers:
)";
  const std::string experiment =
      write("bound.yaml", head +
                              "  pid: {plugin: pid, settings: {loops: [{measured: x, input: u, "
                              "kp: 2, tau_i: 0.5, tau_d: 0}]}}\n");
  const std::string replay =
      write("replay.yaml",
            head + "  replay: {plugin: open_loop, settings: {inputs: bound/inputs.csv}}\n");
  double bound = 0.0;
  double replayed = 0.0;
  bound_and_replay(experiment, replay, "two", bound, replayed);
  EXPECT_NEAR(replayed, bound, 1e-8 * bound);
  const auto pid =
      cli("simulate " + experiment + " --controller pid --scenario two --noise off --out " +
          (dir_ / "pid").string());
  ASSERT_EQ(pid.status, 0) << pid.output;
  EXPECT_LT(bound, total_cost(dir_ / "pid" / "summary.json"));
  // Warm-up: the bound's first three inputs are the loop's 0.5, in each sub-episode.
  const std::string inputs = testing::read_text(dir_ / "bound" / "inputs.csv");
  EXPECT_THAT(inputs, HasSubstr("sub_episode,step,u\n0,0,0.5\n0,1,0.5\n0,2,0.5\n"));
  EXPECT_THAT(inputs, HasSubstr("\n1,0,0.5\n1,1,0.5\n1,2,0.5\n"));
}

// At Cb* = 0.88 the reactor is strongly nonlinear: with the objective's Hessian alone
// (Gauss-Newton) this 119-step problem did not converge in 3000 iterations; with the exact
// Lagrangian Hessian it converges (in 14 iterations when written) to a bound below every controller
// of the case study.
TEST_F(OptimalBoundTest, TheHighOperatingPointBoundConvergesWithTheExactHessian) {
  const auto optimal =
      cli("analyze optimal " + std::string(GAINSCHED_SOURCE_DIR) +
          "/examples/cstr_paper/high_operating_point.yaml --scenario test_high_op --out " +
          (dir_ / "bound").string());
  ASSERT_EQ(optimal.status, 0) << optimal.output;
  const auto summary = nlohmann::json::parse(testing::read_text(dir_ / "bound" / "summary.json"));
  ASSERT_EQ(summary["solves"].size(), 1u);
  EXPECT_EQ(summary["solves"][0]["status"], "solved");
  EXPECT_LE(summary["solves"][0]["dual_infeasibility"].get<double>(), 1e-10);
  EXPECT_LE(summary["solves"][0]["constraint_violation"].get<double>(), 1e-10);
  // docs/results.md: the bound, and nmpc_preview's noise-free cost 1.7358 just above it.
  EXPECT_NEAR(total_cost(dir_ / "bound" / "summary.json"), 1.735735117, 1e-8);
}

TEST_F(OptimalBoundTest, AnOpenLoopCsvWithoutAnInputColumnIsRefusedNamingIt) {
  write("inputs.csv", "step,v\n0,1\n");
  const std::string replay = write("replay.yaml", R"(plant: {plugin: first_order}
loop: {dt: 0.1, controlled: [x]}
scenarios: {s: {steps: 3, setpoints: {x: 1}}}
controllers: {replay: {plugin: open_loop, settings: {inputs: inputs.csv}}}
)");
  const auto result = cli("validate " + replay);
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("controllers.replay.settings.inputs"));
  EXPECT_THAT(result.output, HasSubstr("inputs.csv:1: the header has no column for input 'u'"));
}

TEST_F(OptimalBoundTest, InlineOpenLoopInputsAreAppliedStepByStepThenHeld) {
  const std::string replay = write("replay.yaml", R"(plant: {plugin: first_order}
loop: {dt: 0.1, controlled: [x]}
scenarios: {s: {steps: 4, setpoints: {x: 1}}}
controllers: {replay: {plugin: open_loop, settings: {inputs: {u: [1.5, -2]}}}}
)");
  const auto result =
      cli("simulate " + replay + " --noise off --out " + (dir_ / "inline").string());
  ASSERT_EQ(result.status, 0) << result.output;
  const std::string trajectory = testing::read_text(dir_ / "inline" / "trajectory.csv");
  // sub_episode, step, time, x_sp, u, ...
  EXPECT_THAT(trajectory, HasSubstr("\n0,0,0,1,1.5,"));
  EXPECT_THAT(trajectory, HasSubstr("\n0,1,0.10000000000000001,1,-2,"));
  EXPECT_THAT(trajectory, HasSubstr("\n0,3,0.30000000000000004,1,-2,"));
}

}  // namespace
TEST_F(OptimalBoundTest, AForcedIntegratorAndAHeldInputAreHonoured) {
  const std::string experiment = write("vdv.yaml", R"(plant: {plugin: van_de_vusse}
integrator: {method: dp45, rtol: 1.0e-8, atol: 1.0e-8}
loop: {dt: 0.005, controlled: [cB], cost: {setpoint_error: {cB: 100.0}, input_change: {FV: 1.0e-4}}}
scenarios: {s: {steps: 6, setpoints: {cB: 1.0}}}
controllers: {hold: {plugin: open_loop, settings: {inputs: {FV: [14.19], QK: [-1113.5]}}}}
)");
  const auto chosen =
      cli("analyze optimal " + experiment + " --scenario s --out " + (dir_ / "auto").string());
  ASSERT_EQ(chosen.status, 0) << chosen.output;
  const auto summary = [&](const std::string& folder) {
    return nlohmann::json::parse(testing::read_text(dir_ / folder / "summary.json"));
  };
  EXPECT_THAT(summary("auto")["solves"][0]["model_integrator"].get<std::string>(),
              HasSubstr("dp45 (auto: "));
  const auto forced = cli("analyze optimal " + experiment +
                          " --scenario s --integrator cvode_bdf --hold QK=-1113.5 --out " +
                          (dir_ / "forced").string());
  ASSERT_EQ(forced.status, 0) << forced.output;
  EXPECT_EQ(summary("forced")["solves"][0]["model_integrator"], "cvode_bdf (forced)");
  const std::string inputs = testing::read_text(dir_ / "forced" / "inputs.csv");
  // Every row's QK is the held value.
  std::size_t rows = 0;
  for (std::size_t at = inputs.find('\n'); at + 1 < inputs.size(); at = inputs.find('\n', at + 1)) {
    const std::size_t end = inputs.find('\n', at + 1);
    const std::string row = inputs.substr(at + 1, end - at - 1);
    EXPECT_EQ(row.substr(row.rfind(',') + 1), "-1113.5") << row;
    ++rows;
  }
  EXPECT_EQ(rows, 6U);
  const auto outside = cli("analyze optimal " + experiment + " --scenario s --hold QK=5 --out " +
                           (dir_ / "bad").string());
  EXPECT_EQ(outside.status, 2) << outside.output;
  EXPECT_THAT(outside.output, HasSubstr("--hold: QK = 5 is outside the input's bounds"));
  const auto unknown = cli("analyze optimal " + experiment +
                           " --scenario s --integrator rk4 --out " + (dir_ / "bad").string());
  EXPECT_EQ(unknown.status, 2) << unknown.output;
  EXPECT_THAT(unknown.output, HasSubstr("--integrator: expected auto or one of"));
}

}  // namespace gs
