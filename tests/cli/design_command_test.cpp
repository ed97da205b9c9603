// `gainsched design` and `gainsched analyze operating-points` end to end: the written table
// validates and runs through `gainsched run`, and bad options exit 2 naming the option.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_folder.hpp"

namespace {

namespace fs = std::filesystem;
using gs::testing::CommandResult;
using gs::testing::read_text;
using ::testing::HasSubstr;

CommandResult cli(const std::string& arguments) {
  return gs::testing::run_shell(std::string(GAINSCHED_CLI) + " " + arguments);
}

const std::string kPaper =
    std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/setpoint_tracking.yaml";
const std::string kFourTank =
    std::string(GAINSCHED_SOURCE_DIR) + "/examples/four_tank/decentralised_pi.yaml";
const std::string kDeadTime =
    std::string(GAINSCHED_SOURCE_DIR) + "/examples/first_order/dead_time.yaml";

// The first-order example with its plant parameters replaced, written into `folder`.
std::string first_order(const fs::path& folder, const std::string& parameters) {
  std::string text = read_text(kDeadTime);
  const std::string nominal = "parameters: {K: 1.0, tau: 0.5}";
  text.replace(text.find(nominal), nominal.size(), "parameters: " + parameters);
  fs::create_directories(folder);
  const fs::path file = folder / "first_order.yaml";
  std::ofstream(file) << text;
  return file.string();
}

const std::string kStaticPidOnX = " --controller static_pid --schedule-on x ";

class DesignCommand : public ::testing::Test {
 protected:
  void SetUp() override { out_ = gs::testing::cleared_test_folder("design"); }
  void TearDown() override { fs::remove_all(out_); }
  fs::path out_;
};

TEST_F(DesignCommand, ThePaperCstrTableValidatesAndRunsThroughRun) {
  const fs::path design = out_ / "design";
  CommandResult r = cli("design " + kPaper +
                        " --controller static_pid --schedule-on Cb --grid 0.1:0.8:8 --at V=100 "
                        "--out " +
                        design.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("gain table 'designed_simc_pi' (simc-pi) on Cb: 8 "
                                  "breakpoint(s) of 8"));
  const auto report = nlohmann::json::parse(read_text(design / "report.json"));
  EXPECT_EQ(report["breakpoints"].size(), 8u);
  // The model designed on: the nominal one, plant.parameters (the paper CSTR's UA).
  EXPECT_EQ(report["model"], "nominal");
  EXPECT_EQ(report["model_parameters"]["UA"], 50000.0);
  for (const auto& point : report["points"]) {
    EXPECT_EQ(point["status"], "found");
    for (const auto& loop : point["loops"])
      EXPECT_TRUE(loop["check"]["ran"].get<bool>() || loop["measured"] == "V") << loop.dump();
  }
  // Cb rises with Tc on this branch: every designed kp of the Cb loop is positive.
  for (const auto& kp : report["points"][0]["loops"][0]["written"])
    EXPECT_TRUE(kp.is_number());
  EXPECT_GT(report["points"][0]["loops"][0]["written"]["kp"].get<double>(), 0.0);
  EXPECT_THAT(read_text(design / "controller.yaml"), HasSubstr("plugin: gain_table"));

  r = cli("validate " + (design / "experiment.yaml").string());
  ASSERT_EQ(r.status, 0) << r.output;
  // Without the included case study's optimal bound, which has tests of its own (and takes
  // minutes under the sanitizers).
  const fs::path table_only = design / "table_only.yaml";
  std::ofstream(table_only) << "include: experiment.yaml\nrun: {optimal_bound: false}\n";
  r = cli("run " + table_only.string() + " --seeds 1 --threads 2 --out " + (out_ / "run").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(read_text(out_ / "run" / "summary.md"), HasSubstr("designed_simc_pi"));
}

TEST_F(DesignCommand, TheFourTankTableIsDesignedOnASecondPlant) {
  const CommandResult r = cli("design " + kFourTank +
                              " --controller static_pid --schedule-on h1 --grid 0.1,0.15,0.2 "
                              "--at h2=0.11 --rule imc-pid --out " +
                              out_.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("gain table 'designed_imc_pid' (imc-pid) on h1: 3 "
                                  "breakpoint(s) of 3"));
  const CommandResult v = cli("validate " + (out_ / "experiment.yaml").string());
  EXPECT_EQ(v.status, 0) << v.output;
}

TEST_F(DesignCommand, OperatingPointsReportsThePointsBeyondTheMaximumOfCb) {
  const CommandResult r = cli("analyze operating-points " + kPaper +
                              " --controller static_pid --schedule-on Cb --grid 0.7:0.95:6 "
                              "--at V=100 --out " +
                              out_.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("4 of 6 operating points found on plant 'cstr'"));
  EXPECT_THAT(r.output, HasSubstr("warning: Cb = 0.9: no operating point with Cb = 0.9, V = 100"));
  const std::string csv = read_text(out_ / "operating_points.csv");
  EXPECT_THAT(csv, HasSubstr("Cb_sp,V_sp,Tc,Fin,Ca,Cb,Cc,T,V,status,"));
  EXPECT_THAT(csv, HasSubstr(",found,"));
  EXPECT_THAT(csv, HasSubstr(",not converged,"));
}

TEST_F(DesignCommand, BadOptionsExit2NamingTheOption) {
  CommandResult r =
      cli("design " + kPaper + " --controller static_pid --schedule-on Cb --grid 0.1:0.8 --out " +
          out_.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--grid '0.1:0.8': expected LO:HI:N"));
  r = cli("design " + kPaper +
          " --controller static_pid --schedule-on Cb --grid 0.1:0.8:10001 "
          "--at V=100 --out " +
          out_.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("1 <= N <= 10000, limits::design_grid_points) or a "
                                  "comma-separated list of at most 10000 numbers"));
  r = cli("design " + kPaper + " --controller static_pid --schedule-on Cb --grid 0.1:0.8:3 --out " +
          out_.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--at V=VALUE is needed"));
  r = cli("design " + kPaper +
          " --controller pure_rl --schedule-on Cb --grid 0.1:0.8:3 --at V=100 --out " +
          out_.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--controller pure_rl: its settings have no loops:"));
  EXPECT_FALSE(fs::exists(out_ / "controller.yaml"));
}

// Reliability round 2, case 16: --name becomes a controller's name and part of the written
// experiment's name; it is checked by the one identifier rule before anything is designed.
TEST_F(DesignCommand, ANameThatTheWrittenExperimentCouldNotUseIsRefusedBeforeDesigning) {
  const std::string design = "design " + kDeadTime + kStaticPidOnX + "--grid 1 --out " +
                             (out_ / "d").string() + " --name ";
  CommandResult r = cli(design + "../../evil");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: --name '../../evil': the controller name starts with "
                                  "'.': a name that becomes a file or folder name is 1 to 100 "
                                  "bytes of UTF-8"));
  r = cli(design + "a/b");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: --name 'a/b': the controller name contains '/'"));
  r = cli(design + std::string(90, 'n'));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the written experiment's name 'first_order_dead_time_nnnn"));
  EXPECT_THAT(r.output, HasSubstr("(<experiment>_<name>) is 112 bytes long, more than the limit "
                                  "of 100 (limits::identifier_bytes): give a name of at most 78 "
                                  "bytes"));
  r = cli(design + "cirl");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: --name 'cirl': experiment 'first_order_dead_time' "
                                  "already has a controller named 'cirl' (controllers: "
                                  "static_pid, cirl"));
  EXPECT_FALSE(fs::exists(out_ / "d")) << "refused before anything was written";
  // 78 bytes is the longest name that fits.
  r = cli(design + std::string(78, 'n'));
  ASSERT_EQ(r.status, 0) << r.output;
  r = cli("validate " + (out_ / "d" / "experiment.yaml").string());
  EXPECT_EQ(r.status, 0) << r.output;
}

// Case 21: a point whose loop cannot be tuned says which loop and why, with its grid value, and
// what was computed is written even when no point is usable.
TEST_F(DesignCommand, NoUsablePointNamesEachPointsReasonAndKeepsWhatWasComputed) {
  const std::string unstable = first_order(out_, "{K: 1.0, tau: -0.5}");
  const CommandResult r =
      cli("design " + unstable + kStaticPidOnX + "--grid 0.5,1 --out " + (out_ / "d").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: design: no grid point gave a usable local design:\n"
                                  "  x = 0.5: a loop could not be tuned: loop x <- u: the linear "
                                  "model is unstable (eigenvalue 2+0i of A): it has no step "
                                  "response to fit\n  x = 1: a loop could not be tuned: loop x "
                                  "<- u: the linear model is unstable"));
  EXPECT_THAT(r.output, HasSubstr("local_designs.csv"));
  EXPECT_THAT(read_text(out_ / "d" / "local_designs.csv"),
              HasSubstr("the linear model is unstable (eigenvalue 2+0i of A)"));
  EXPECT_TRUE(fs::exists(out_ / "d" / "operating_points.csv"));
  const auto report = nlohmann::json::parse(read_text(out_ / "d" / "report.json"));
  EXPECT_THAT(report["points"][0]["problem"].get<std::string>(),
              HasSubstr("a loop could not be tuned: loop x <- u: the linear model is unstable"));
  EXPECT_FALSE(fs::exists(out_ / "d" / "controller.yaml"));
  EXPECT_FALSE(fs::exists(out_ / "d" / "experiment.yaml"));
}

// Case 22: the number a singular Jacobian is reported with is the one that decided, the unit
// "1" is not printed as a value, and an overflow is not blamed on a singular Jacobian.
TEST_F(DesignCommand, OperatingPointProblemsSayWhatHappened) {
  CommandResult r = cli("analyze operating-points " + first_order(out_, "{K: 0.0, tau: 0.5}") +
                        kStaticPidOnX + "--grid 1 --out " + (out_ / "k0").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("is singular (rank 1 of 2, after scaling rows and columns)"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("reciprocal condition number 0.5")));
  r = cli("analyze operating-points " + first_order(out_, "{K: 1.0e-300, tau: 0.5}") +
          kStaticPidOnX + "--grid 1 --out " + (out_ / "tiny").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no operating point with x = 1 within bounds: it needs u = "
                                  "1e+300, above its upper bound 10"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("singular")));
  r = cli("design " + kDeadTime + kStaticPidOnX + "--grid 1e308 --out " + (out_ / "d").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("x = 1e+308: no operating point with x = 1e+308"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("singular")));
}

// Case 27: no point found: no figure attempted, exit 1.
TEST_F(DesignCommand, OperatingPointsWithNoPointFoundDrawNothingAndExit1) {
  const CommandResult r = cli("analyze operating-points " + kDeadTime + kStaticPidOnX +
                              "--grid 1e6 --out " + out_.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("0 of 1 operating points found on plant 'first_order' (no "
                                  "figure: nothing to draw)"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("gnuplot")));
  EXPECT_TRUE(fs::exists(out_ / "operating_points.csv"));
  EXPECT_FALSE(fs::exists(out_ / "operating_points.gp"));
  EXPECT_FALSE(fs::exists(out_ / "operating_points.gp.log"));
}

// Small things of issue 23: `analyze operating-points` without --controller.
TEST_F(DesignCommand, OperatingPointsWithoutControllerSayWhatIsExpected) {
  // Two controllers have loops: neither is guessed.
  CommandResult r = cli("analyze operating-points " + kDeadTime + " --schedule-on x --grid 1 " +
                        "--out " + out_.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: analyze operating-points needs --controller NAME: the "
                                  "controller whose loops give the pairing and PID conventions, "
                                  "one with loops: (a pid, cirl or gain_table); experiment "
                                  "'first_order_dead_time' has static_pid, cirl"));
  r = cli("analyze operating-points " + kDeadTime + " --controller static_pid --grid 1 --out " +
          out_.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("needs --schedule-on VAR: the controlled variable of a loop of "
                                  "controller 'static_pid' to sweep (x)"));
  // The only controller with loops is the one meant.
  const fs::path one = out_ / "one.yaml";
  fs::create_directories(out_);
  std::ofstream(one) << R"(name: one_pid
plant: {plugin: first_order, parameters: {K: 1.0, tau: 0.5}}
loop: {dt: 0.1, controlled: [x]}
scenarios:
  s: {steps: 10, setpoints: {x: {blocks: [1.0], block_steps: 10}}}
controllers:
  rl: {plugin: mlp, settings: {observation: {history: 1, measurements: {x: [-3, 3]}}, inputs: {u: [0, 1]}, network: {hidden: [2]}}}
  only_pid:
    plugin: pid
    settings:
      loops: [{measured: x, input: u, kp: 0.7, tau_i: 0.5, tau_d: 0.0,
               bounds: {kp: [0, 3], tau_i: [0.05, 3], tau_d: [0, 0.5]}}]
)";
  r = cli("analyze operating-points " + one.string() + " --schedule-on x --grid 0.5,1 --out " +
          (out_ / "op").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 of 2 operating points found on plant 'first_order'"));
}

}  // namespace

// Issue 25: a breakpoint outside a declared level limit is warned of on the terminal and in
// report.json, naming the point, the variable, its value and the limit (x = u at steady state).
TEST_F(DesignCommand, WarnsOfABreakpointOutsideADeclaredConstraint) {
  fs::create_directories(out_);
  const fs::path file = out_ / "limited.yaml";
  std::ofstream(file) << "include: \"" << kDeadTime << "\"\nname: limited\n"
                      << "loop: {constraints: {x: {max: 1.2}, u: {min: 0.6}}}\n";
  const CommandResult r = cli("design " + file.string() + kStaticPidOnX +
                              "--grid 0.5,1,1.5 --out " + (out_ / "d").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string below =
      "operating point x = 0.5: input 'u' = 0.5 is below its min 0.6 (loop.constraints)";
  const std::string above =
      "operating point x = 1.5: state 'x' = 1.5 is above its max 1.2 (loop.constraints)";
  EXPECT_THAT(r.output, HasSubstr("warning: " + below + "\nwarning: " + above + "\n"));
  const auto report = nlohmann::json::parse(read_text(out_ / "d" / "report.json"));
  EXPECT_EQ(report["constraint_warnings"], nlohmann::json({below, above}));
}

// The operating points' figure names the scheduled variable, and a name's _ is no subscript
// (gnuplot's enhanced text is off).
TEST_F(DesignCommand, OperatingPointsFigureIsTitledWithTheScheduledVariableVerbatim) {
  const CommandResult r = cli("analyze operating-points " + kDeadTime + kStaticPidOnX +
                              "--grid 0.5,1 --out " + out_.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string script = read_text(out_ / "operating_points.gp");
  EXPECT_THAT(script, HasSubstr("set terminal pngcairo noenhanced size 800,340\n"));
  EXPECT_THAT(script, HasSubstr("title \"operating points: the inputs at each x setpoint\"\n"));
}
