// `gainsched design` and `gainsched analyze operating-points` end to end: the written table
// validates and runs through `gainsched run`, and bad options exit 2 naming the option.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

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

class DesignCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = fs::temp_directory_path() /
           ("gainsched-design-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(out_);
  }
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

}  // namespace
