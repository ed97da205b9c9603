// Steady states, gain matrices, RGA and the `analysis:` section, on the paper's CSTR.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

constexpr const char* kPid = R"(
controllers:
  pid:
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
)";

std::unique_ptr<Experiment> paper(const std::string& extra = "") {
  return Experiment::parse(std::string("preset: paper\n") + kPid + extra, "analysis.yaml");
}

std::string error_of(const std::string& extra) {
  try {
    const auto experiment = paper(extra);
    analysis_settings(*experiment);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << extra;
  return "";
}

class CstrSteadyState : public ::testing::Test {
 protected:
  void SetUp() override {
    experiment_ = paper();
    settings_ = analysis_settings(*experiment_);
  }
  const Plant& plant() const { return experiment_->plant(); }
  std::size_t state(const char* name) const { return plant().state_index(name); }
  std::unique_ptr<Experiment> experiment_;
  AnalysisSettings settings_;
};

TEST_F(CstrSteadyState, SettlesWithZeroDerivativeAndClosesTheMassBalance) {
  const RgaAnalysis& rga = settings_.rga;
  for (const double caf : {1.0, 1.5}) {
    OperatingConditions conditions = rga.conditions;
    conditions.disturbances[plant().disturbance_index("Caf")] = caf;
    SteadyStateSolver solver(plant(), rga.options);
    const SteadyState s = solver.solve(rga.initial_state, conditions);
    ASSERT_TRUE(s.converged) << s.problem;
    std::vector<double> dxdt(plant().state_count());
    EXPECT_LE(steady_state_residual(plant(), s.state, conditions, dxdt), rga.options.tolerance);
    for (std::size_t i = 0; i < dxdt.size(); ++i) {
      EXPECT_LE(std::abs(dxdt[i]), 1e-9 * std::max(1.0, std::abs(s.state[i])))
          << plant().states()[i].name;
    }
    // With Fin = Fout, the total concentration balance d(Ca+Cb+Cc)/dt = (Fin Caf - Fout
    // (Ca+Cb+Cc)) / V is zero only at Ca + Cb + Cc = Caf; V does not move from its 100.
    EXPECT_NEAR(s.state[state("Ca")] + s.state[state("Cb")] + s.state[state("Cc")], caf, 1e-8);
    EXPECT_DOUBLE_EQ(s.state[state("V")], 100.0);
    EXPECT_GT(s.state[state("Cb")], 0.0);
  }
}

TEST_F(CstrSteadyState, ReportsAnIntegratingVolumeThatNeverSettles) {
  OperatingConditions conditions = settings_.rga.conditions;
  conditions.inputs[plant().input_index("Fin")] = 100.5;
  SteadyStateOptions options = settings_.rga.options;
  options.max_time = 50.0;
  SteadyStateSolver solver(plant(), options);
  const SteadyState s = solver.solve(settings_.rga.initial_state, conditions);
  EXPECT_FALSE(s.converged);
  EXPECT_THAT(s.problem, HasSubstr("not settled after integrating 50"));
  EXPECT_THAT(s.problem, HasSubstr("V (dV/dt = 0.5)"));
}

TEST_F(CstrSteadyState, SweepOfThePresetCoversTheOperatingSpace) {
  SteadyStateAnalysis analysis = settings_.steady_state;
  ASSERT_EQ(analysis.sweep.size(), 1u);
  EXPECT_EQ(analysis.sweep[0].values.size(), 161u);
  EXPECT_DOUBLE_EQ(analysis.sweep[0].values.front(), 290.0);
  EXPECT_DOUBLE_EQ(analysis.sweep[0].values.back(), 450.0);
  analysis.sweep[0].values = {290.0, 320.0, 350.0, 390.0, 420.0};
  const auto points = sweep_steady_states(plant(), analysis.initial_state, analysis.conditions,
                                          analysis.sweep, analysis.options, false);
  ASSERT_EQ(points.size(), 5u);
  std::vector<double> cb;
  for (const auto& p : points) {
    ASSERT_TRUE(p.result.converged) << p.result.problem;
    cb.push_back(p.result.state[state("Cb")]);
  }
  // The paper's operating space: Cb rises with Tc, peaks near 390 K and falls beyond, as B -> C
  // takes over.
  EXPECT_LT(cb[0], cb[1]);
  EXPECT_LT(cb[1], cb[2]);
  EXPECT_GT(cb[3], 0.8);
  EXPECT_LT(cb[4], cb[3]);
}

TEST(Rga, OfAKnownMatrixAndItsRowAndColumnSums) {
  Eigen::MatrixXd k(2, 2);
  k << 1, 2, 3, 4;
  const Eigen::MatrixXd rga = relative_gain_array(k);
  // lambda_11 = k11 k22 / (k11 k22 - k12 k21) = 4 / (4 - 6) = -2.
  EXPECT_NEAR(rga(0, 0), -2.0, 1e-12);
  EXPECT_NEAR(rga(0, 1), 3.0, 1e-12);
  EXPECT_NEAR(rga(1, 0), 3.0, 1e-12);
  EXPECT_NEAR(rga(1, 1), -2.0, 1e-12);
  EXPECT_EQ(suggest_pairing(rga), (std::vector<std::size_t>{1, 0}));

  Eigen::MatrixXd k3(3, 3);
  k3 << 2.0, -0.3, 0.7, 0.1, 1.5, -0.4, 0.9, 0.2, 3.0;
  const Eigen::MatrixXd rga3 = relative_gain_array(k3);
  for (Eigen::Index i = 0; i < 3; ++i) {
    EXPECT_NEAR(rga3.row(i).sum(), 1.0, 1e-12);
    EXPECT_NEAR(rga3.col(i).sum(), 1.0, 1e-12);
  }
  EXPECT_EQ(suggest_pairing(rga3), (std::vector<std::size_t>{0, 1, 2}));

  Eigen::MatrixXd tie(2, 2);
  tie << 0.5, 0.5, 0.5, 0.5;
  EXPECT_EQ(suggest_pairing(tie), (std::vector<std::size_t>{0, 1}));  // lambda_11 >= 0.5
  Eigen::MatrixXd singular(2, 2);
  singular << 1, 2, 2, 4;
  EXPECT_THROW(relative_gain_array(singular), Error);
  EXPECT_THROW(relative_gain_array(Eigen::MatrixXd::Ones(2, 3)), Error);
}

// The paper's appendix: RGA = [[0.0003, 0.9997], [0.9997, 0.0003]] for outputs (Cb, V) and inputs
// (Fin, Tc). V does not depend on Tc at all, so K(V, Tc) = 0 and the RGA is [[0, 1], [1, 0]]
// exactly; the paper's 0.0003 is within the noise of its simulations.
TEST_F(CstrSteadyState, RgaOfThePresetMatchesThePaper) {
  const RgaAnalysis& rga = settings_.rga;
  ASSERT_TRUE(rga.gains.horizon.has_value());
  const GainMatrix gains =
      gain_matrix(plant(), rga.initial_state, rga.conditions, rga.gains, rga.options);
  const Eigen::MatrixXd lambda = relative_gain_array(gains.gain);
  EXPECT_EQ(gains.gain(1, 1), 0.0);                         // dV/dTc
  EXPECT_NEAR(gains.gain(1, 0), *rga.gains.horizon, 1e-6);  // dV/dFin = horizon
  const double paper[2][2] = {{0.0003, 0.9997}, {0.9997, 0.0003}};
  for (Eigen::Index i = 0; i < 2; ++i) {
    for (Eigen::Index j = 0; j < 2; ++j)
      EXPECT_NEAR(lambda(i, j), paper[i][j], 5e-4);
    EXPECT_NEAR(lambda.row(i).sum(), 1.0, 1e-12);
    EXPECT_NEAR(lambda.col(i).sum(), 1.0, 1e-12);
  }
  // Cb with Tc (column 1), V with Fin (column 0).
  EXPECT_EQ(suggest_pairing(lambda), (std::vector<std::size_t>{1, 0}));
}

TEST_F(CstrSteadyState, SteadyStateGainsRefuseTheIntegratingVolume) {
  RgaAnalysis rga = settings_.rga;
  rga.gains.horizon.reset();
  rga.options.max_time = 100.0;
  try {
    gain_matrix(plant(), rga.initial_state, rga.conditions, rga.gains, rga.options);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no steady state with Fin = 100.1"));
    EXPECT_THAT(e.what(), HasSubstr("V (dV/dt = 0.1"));
    EXPECT_THAT(e.what(), HasSubstr("analysis.rga.horizon"));
  }
}

TEST(AnalysisSection, DefaultsWithoutASection) {
  const auto experiment = Experiment::parse(R"(
plant: {plugin: cstr}
loop: {dt: 0.5, controlled: [Cb]}
scenarios: {s: {steps: 3, setpoints: {Cb: 0.5}}}
controllers:
  pid:
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0.01, 20], tau_d: [0.01, 10]}}
)",
                                            "plain.yaml");
  const AnalysisSettings a = analysis_settings(*experiment);
  ASSERT_EQ(a.steady_state.sweep.size(), 1u);
  EXPECT_EQ(a.steady_state.sweep[0].input, 0u);  // Tc over its bounds
  EXPECT_EQ(a.steady_state.sweep[0].values.size(), 101u);
  EXPECT_DOUBLE_EQ(a.steady_state.sweep[0].values.back(), 450.0);
  EXPECT_DOUBLE_EQ(a.steady_state.options.interval, 0.5);
  EXPECT_DOUBLE_EQ(a.steady_state.options.max_time, 5000.0);
  EXPECT_EQ(a.steady_state.outputs, (std::vector<std::size_t>{1}));
  EXPECT_DOUBLE_EQ(a.steady_state.initial_state[4], 102.0);
  // One controlled variable and two inputs: the default RGA is not square, which matters only
  // when the RGA is asked for (the CLI refuses then); naming one input makes it square.
  EXPECT_EQ(a.rga.gains.inputs.size(), 2u);
  const AnalysisSettings b =
      parse_analysis(ConfigNode::parse("{rga: {inputs: {Tc: 300}}}", "x.yaml"), *experiment);
  EXPECT_EQ(b.rga.gains.inputs, (std::vector<std::size_t>{0}));
  EXPECT_DOUBLE_EQ(b.rga.conditions.inputs[0], 300.0);
}

TEST(AnalysisSection, RefusesBadKeysAndNames) {
  EXPECT_THAT(error_of("analysis: {rga: {horizn: 3}}\n"),
              HasSubstr("analysis.rga.horizn: unknown key 'horizn'; did you mean 'horizon'?"));
  EXPECT_THAT(error_of("analysis: {steady_states: {}}\n"),
              HasSubstr("unknown key 'steady_states'; did you mean 'steady_state'?"));
  EXPECT_THAT(error_of("analysis: {rga: {outputs: [Cbb, V]}}\n"),
              HasSubstr("analysis.rga.outputs[0]: the plant has no state named 'Cbb'; did you "
                        "mean 'Cb'?"));
  EXPECT_THAT(error_of("analysis: {steady_state: {sweep: {Tcc: [290, 450, 3]}}}\n"),
              HasSubstr("analysis.steady_state.sweep.Tcc: the plant has no input named 'Tcc'"));
  EXPECT_THAT(error_of("analysis: {steady_state: {sweep: {Tc: [200, 450, 3]}}}\n"),
              HasSubstr("Tc = 200 is outside the bounds of input 'Tc' [290, 450]"));
  EXPECT_THAT(error_of("analysis: {steady_state: {sweep: {Tc: [290, 450, 1]}}}\n"),
              HasSubstr("expected at least 2 points"));
  EXPECT_THAT(error_of("analysis: {steady_state: {inputs: {Tc: 300}}}\n"),
              HasSubstr("input 'Tc' is swept; it cannot also be held"));
  EXPECT_THAT(error_of("analysis: {rga: {outputs: [Cb]}}\n"),
              HasSubstr("analysis.rga: the RGA needs as many outputs as inputs, found 1 output(s) "
                        "and 2 input(s)"));
  EXPECT_THAT(error_of("analysis: {rga: {horizon: -1}}\n"),
              HasSubstr("analysis.rga.horizon: expected a positive number, found '-1'"));
  EXPECT_THAT(error_of("analysis: {rga: {disturbances: {Cab: 1}}}\n"),
              HasSubstr("no disturbance named 'Cab'; did you mean 'Caf'?"));
  EXPECT_THAT(error_of("analysis: {rga: {initial_state: {T: hot}}}\n"),
              HasSubstr("analysis.rga.initial_state.T: expected a number, found 'hot'"));
}

TEST(AnalysisSection, AFilesSweepAndColumnsReplaceThePresetsInsteadOfMergingWithThem) {
  const auto experiment = paper(R"(
analysis:
  steady_state: {sweep: {Fin: [99, 101, 3]}}
  rga: {inputs: {Tc: 302, Fin: 100}}
)");
  const AnalysisSettings a = analysis_settings(*experiment);
  const Plant& plant = experiment->plant();
  // The preset sweeps Tc and holds Fin; this file sweeps Fin alone, Tc at its nominal value.
  ASSERT_EQ(a.steady_state.sweep.size(), 1u);
  EXPECT_EQ(a.steady_state.sweep[0].input, plant.input_index("Fin"));
  EXPECT_DOUBLE_EQ(a.steady_state.conditions.inputs[plant.input_index("Tc")], 302.0);
  // The preset's other keys still apply.
  EXPECT_DOUBLE_EQ(a.steady_state.initial_state[plant.state_index("V")], 100.0);
  EXPECT_EQ(a.rga.gains.inputs,
            (std::vector<std::size_t>{plant.input_index("Tc"), plant.input_index("Fin")}));
  EXPECT_TRUE(a.rga.gains.horizon.has_value());
}

gs::testing::CommandResult run_cli(const std::string& arguments) {
  return gs::testing::run_shell(std::string(GAINSCHED_CLI) + " " + arguments);
}

TEST(AnalyzeCommand, RgaAndSteadyStatesOfTheStaticPidExample) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / "gainsched-analyze-test";
  fs::remove_all(out);
  const std::string example =
      std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/static_pid.yaml";

  gs::testing::CommandResult r =
      run_cli("analyze rga " + example + " --out " + (out / "rga").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Cb <- Tc"));
  EXPECT_THAT(r.output, HasSubstr("V <- Fin"));
  std::ifstream file(out / "rga" / "rga.json");
  const nlohmann::json rga = nlohmann::json::parse(file);
  EXPECT_EQ(rga["inputs"], nlohmann::json({"Fin", "Tc"}));
  EXPECT_NEAR(rga["rga"][0][1].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(rga["pairing"][0]["input"], "Tc");
  r = run_cli("analyze rga " + example + " --out " + (out / "rga").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("already exists"));

  r = run_cli("analyze steady-state " + example + " --out " + (out / "ss").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("161 steady states"));
  EXPECT_TRUE(fs::exists(out / "ss" / "steady_states.csv"));
  std::ifstream csv(out / "ss" / "steady_states.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "Tc,Fin,Ca,Cb,Cc,T,V,converged,residual,time");
  if (std::system("gnuplot --version > /dev/null 2>&1") == 0) {
    EXPECT_GT(fs::file_size(out / "ss" / "steady_states.png"), 1000u);
    EXPECT_GT(fs::file_size(out / "ss" / "steady_states.svg"), 1000u);
  }
  fs::remove_all(out);
}

// A 2-D grid (v1 x v2 of four_tank): the figure's script holds one curve per v2 value, each with
// the 4 v1 points in order. Picking a curve's rows out of the whole CSV with NaN elsewhere (the
// old script) broke the line after every point and drew an empty plot.
TEST(AnalyzeCommand, TwoDimensionalSweepPlotsOneUnbrokenCurvePerSecondInput) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / "gainsched-analyze-2d-test";
  fs::remove_all(out);
  fs::create_directories(out);
  std::ifstream example(std::string(GAINSCHED_SOURCE_DIR) +
                        "/examples/four_tank/decentralised_pi.yaml");
  std::string text((std::istreambuf_iterator<char>(example)), std::istreambuf_iterator<char>());
  const std::string section = "analysis:\n";
  ASSERT_NE(text.find(section), std::string::npos);
  text.replace(text.find(section), section.size(),
               section +
                   "  steady_state: {sweep: {v1: [3, 6, 4], v2: [5, 7, 3]}, "
                   "outputs: [h1, h2]}\n");
  std::ofstream(out / "grid.yaml") << text;

  const gs::testing::CommandResult r = run_cli(
      "analyze steady-state " + (out / "grid.yaml").string() + " --out " + (out / "ss").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("12 steady states of plant 'four_tank'"));
  std::ifstream script_file(out / "ss" / "steady_states.gp");
  ASSERT_TRUE(script_file) << "no steady_states.gp";
  std::vector<std::string> lines;
  for (std::string line; std::getline(script_file, line);)
    lines.push_back(line);
  for (int curve = 0; curve < 3; ++curve) {
    const std::string opening = "$curve" + std::to_string(curve) + " << EOD";
    const auto at = std::find(lines.begin(), lines.end(), opening);
    ASSERT_NE(at, lines.end()) << "no datablock " << opening;
    ASSERT_LT(at + 6, lines.end());
    EXPECT_EQ(*(at + 1), "v1,h1,h2");
    double previous_v1 = 0.0;
    double previous_h1 = 0.0;
    for (int row = 0; row < 4; ++row) {
      const std::string& line = *(at + 2 + row);
      EXPECT_EQ(line.find("NaN"), std::string::npos) << line;
      const double v1 = std::stod(line.substr(0, line.find(',')));
      const double h1 = std::stod(line.substr(line.find(',') + 1));
      EXPECT_DOUBLE_EQ(v1, 3.0 + row) << line;
      // Tank 1 is fed by gamma1 k1 v1: its level rises with v1 on every curve.
      if (row > 0) {
        EXPECT_GT(h1, previous_h1) << line;
      }
      previous_v1 = v1;
      previous_h1 = h1;
    }
    EXPECT_EQ(previous_v1, 6.0);
    EXPECT_EQ(*(at + 6), "EOD");
  }
  EXPECT_EQ(std::find(lines.begin(), lines.end(), "$curve3 << EOD"), lines.end());
  const auto h2_panel = std::find_if(lines.begin(), lines.end(), [](const std::string& line) {
    return line.rfind("plot $curve0 using 1:3 with lines", 0) == 0;
  });
  ASSERT_NE(h2_panel, lines.end()) << "no h2 panel drawing $curve0";
  EXPECT_THAT(*h2_panel, HasSubstr("$curve2 using 1:3 with lines lw 2 title \"v2 = 7\""));
  EXPECT_EQ(h2_panel->find("NaN"), std::string::npos) << *h2_panel;
  if (std::system("gnuplot --version > /dev/null 2>&1") == 0) {
    std::ifstream svg_file(out / "ss" / "steady_states.svg");
    const std::string svg((std::istreambuf_iterator<char>(svg_file)),
                          std::istreambuf_iterator<char>());
    EXPECT_THAT(svg, HasSubstr("v2 = 6"));
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace gs
