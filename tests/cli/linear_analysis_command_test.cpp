// `gainsched design`'s margins (report.json, margins.csv, --plot), `gainsched analyze linear`
// on the table it wrote (the same margins at a breakpoint), and the unreachable-setpoint warning
// of validate and simulate with its --no-setpoint-check.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "test_folder.hpp"

namespace {

namespace fs = std::filesystem;
using gs::testing::CommandResult;
using gs::testing::read_text;
using ::testing::HasSubstr;
using ::testing::Not;

CommandResult cli(const std::string& arguments) {
  return gs::testing::run_shell(std::string(GAINSCHED_CLI) + " " + arguments);
}

const std::string kPaper =
    std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/setpoint_tracking.yaml";
const std::string kHighOperatingPoint =
    std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/high_operating_point.yaml";
const std::string kStaticPid =
    std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/static_pid.yaml";

class LinearAnalysisCommand : public ::testing::Test {
 protected:
  void SetUp() override { out_ = gs::testing::cleared_test_folder("linear_analysis"); }
  void TearDown() override { fs::remove_all(out_); }
  fs::path out_;
};

TEST_F(LinearAnalysisCommand, DesignMarginsAreThoseOfTheWrittenTableAtEachBreakpoint) {
  const fs::path design = out_ / "design";
  CommandResult r = cli("design " + kPaper +
                        " --controller static_pid --schedule-on Cb --grid 0.1:0.85:6 --at V=100 "
                        "--plot --out " +
                        design.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* file : {"margins.csv", "bode.png", "step_responses.png", "bode.gp"})
    EXPECT_TRUE(fs::exists(design / file)) << file;
  EXPECT_THAT(read_text(design / "margins.csv"),
              HasSubstr("Cb_sp,measured,input,kp,tau_i,tau_d,gain_margin,gain_margin_db,"));
  const auto report = nlohmann::json::parse(read_text(design / "report.json"));
  const auto& at_07 = report["points"][4];
  ASSERT_EQ(at_07["setpoints"][0], 0.7);
  ASSERT_EQ(at_07["margins"].size(), 2u);
  const auto& cb = at_07["margins"][0];
  EXPECT_EQ(cb["measured"], "Cb");
  EXPECT_TRUE(cb["closed_loop_stable"].get<bool>());
  // Every point's Cb loop is stable; the one at 0.85, where the check overshoots, has almost no
  // gain margin left and a large sensitivity peak.
  for (const auto& point : report["points"])
    EXPECT_TRUE(point["margins"][0]["closed_loop_stable"].get<bool>());
  const auto& cb_085 = report["points"][5]["margins"][0];
  EXPECT_LT(cb_085["gain_margin"].get<double>(), 1.1);
  EXPECT_GT(cb_085["sensitivity_peak"].get<double>(), 10.0);
  EXPECT_GT(cb["gain_margin"].get<double>(), 2.0);

  // The table, run by analyze linear at the breakpoint: gains read from the controller itself.
  const fs::path linear = out_ / "linear";
  r = cli("analyze linear " + (design / "experiment.yaml").string() +
          " --controller designed_simc_pi --at Cb=0.7 --at V=100 --out " + linear.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("linear analysis of controller 'designed_simc_pi' at Cb = 0.7, "
                                  "V = 100 (plant 'cstr'"));
  EXPECT_THAT(r.output, HasSubstr("closed loop stable"));
  const auto analysis = nlohmann::json::parse(read_text(linear / "linear.json"));
  for (std::size_t l = 0; l < 2; ++l) {
    const auto& a = analysis["margins"][l];
    const auto& d = at_07["margins"][l];
    for (const char* key :
         {"gain_margin", "phase_margin_deg", "delay_margin", "sensitivity_peak"}) {
      EXPECT_NEAR(a[key].get<double>(), d[key].get<double>(), 1e-6 * d[key].get<double>())
          << l << " " << key;
    }
  }
  EXPECT_TRUE(fs::exists(linear / "margins.csv"));
}

TEST_F(LinearAnalysisCommand, AnalyzeLinearNeedsEveryLoopsValueAndAReachablePoint) {
  CommandResult r = cli("analyze linear " + kPaper + " --controller static_pid --at Cb=0.7 --out " +
                        (out_ / "a").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--at V=VALUE is needed"));
  r = cli("analyze linear " + kPaper + " --controller static_pid --at Cb=0.9 --at V=100 --out " +
          (out_ / "b").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("analyze linear: no operating point at Cb = 0.9, V = 100"));
}

TEST_F(LinearAnalysisCommand, ValidateWarnsOfTheHighOperatingPointOnly) {
  CommandResult r = cli("validate " + kHighOperatingPoint);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(
      r.output,
      HasSubstr("warning: scenario 'test_high_op' (from step 40): the setpoint Cb = 0.88 is "
                "not a steady state the plant can reach: the largest steady Cb is about "
                "0.8555, at Tc = 395 K"));
  EXPECT_THAT(r.output, Not(HasSubstr("scenario 'test'")));
  r = cli("validate --no-setpoint-check " + kHighOperatingPoint);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, Not(HasSubstr("not a steady state the plant can reach")));
}

TEST_F(LinearAnalysisCommand, SimulateChecksTheScenarioItRuns) {
  CommandResult r =
      cli("simulate " + kStaticPid + " --scenario test --out " + (out_ / "t").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, Not(HasSubstr("not a steady state the plant can reach")));
  r = cli("simulate " + kStaticPid + " --scenario test_high_op --out " + (out_ / "h").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("warning: scenario 'test_high_op' (from step 40): the setpoint "
                                  "Cb = 0.88"));
}

}  // namespace
