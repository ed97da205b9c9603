// `gainsched design` as an engineer uses its result: the verdicts on the terminal, in
// report.json and controller.yaml, `--strict`'s exit status, and the export: controller.yaml is
// a fragment that `include:` merges, and `--into EXP --as NAME` writes an experiment comparing
// the table in EXP, whose results are the designed experiment's bit for bit.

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
const std::string kDeadTime =
    std::string(GAINSCHED_SOURCE_DIR) + "/examples/first_order/dead_time.yaml";

class DesignExport : public ::testing::Test {
 protected:
  void SetUp() override { out_ = gs::testing::cleared_test_folder("design-export"); }
  void TearDown() override { fs::remove_all(out_); }
  fs::path out_;
};

TEST_F(DesignExport, TheCstrFoldPointFailsAndStrictExits1) {
  const fs::path design = out_ / "cstr";
  const std::string command = "design " + kPaper +
                              " --controller static_pid --schedule-on Cb --grid 0.1:0.85:6 "
                              "--at V=100 --force --out " +
                              design.string();
  CommandResult r = cli(command);
  ASSERT_EQ(r.status, 0) << r.output;  // without --strict a failed check is reported, not fatal
  EXPECT_THAT(r.output, HasSubstr("  Cb = 0.85   failed: loop Cb <- Tc: model fit error 0.378 > "
                                  "0.1; check overshoot 355 % > 100 %"));
  EXPECT_THAT(r.output, HasSubstr("verdicts: 5 passed, 0 warning, 1 failed\n"));
  EXPECT_THAT(r.output, Not(HasSubstr("Cb = 0.7    passed")));  // one line per point not passed
  const auto report = nlohmann::json::parse(read_text(design / "report.json"));
  EXPECT_EQ(report["verdicts"]["failed"], 1);
  EXPECT_EQ(report["verdicts"]["thresholds"]["overshoot_failed"], 100.0);
  EXPECT_EQ(report["points"][5]["verdict"], "failed");
  EXPECT_EQ(report["points"][0]["verdict"], "passed");
  EXPECT_EQ(report["points"][5]["loops"][0]["check"]["steps"], 20);
  const std::string table = read_text(design / "controller.yaml");
  EXPECT_THAT(table, HasSubstr("# verdicts: 5 passed, 0 warning, 1 failed\n"));
  EXPECT_THAT(table, HasSubstr("#   Cb = 0.85: failed: loop Cb <- Tc: model fit error"));

  r = cli(command + " --strict");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("verdicts: 5 passed, 0 warning, 1 failed (--strict: exit 1)"));
  // The thresholds are the command line's: with room for the fold point's check, it warns.
  r = cli(command +
          " --strict --threshold overshoot_failed=1000 --threshold "
          "final_error_failed=10");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("verdicts: 5 passed, 1 warning, 0 failed"));
  r = cli(command + " --threshold overshoot=10");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--threshold overshoot=10: unknown threshold 'overshoot'; "
                                  "expected one of overshoot_warning, overshoot_failed"));
}

TEST_F(DesignExport, TheIncludedFragmentReproducesTheDesignedTableBitwise) {
  const fs::path design = out_ / "first-order";
  CommandResult r = cli("design " + kDeadTime +
                        " --controller static_pid --schedule-on x --grid 0.5:2:4 --into " +
                        kDeadTime + " --as dead_time_compared --out " + design.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("verdicts: 4 passed, 0 warning, 0 failed"));
  const fs::path compared = design / "dead_time_compared.yaml";
  EXPECT_THAT(r.output, HasSubstr("comparison in " + compared.string()));
  // It includes the experiment and the fragment, and adds the table to what `run` compares.
  const std::string text = read_text(compared);
  EXPECT_THAT(text, HasSubstr("include: ["));
  EXPECT_THAT(text, HasSubstr("examples/first_order/dead_time.yaml, controller.yaml]\n"));
  EXPECT_THAT(text, HasSubstr("name: dead_time_compared\n"));
  EXPECT_THAT(text, HasSubstr("run: {controllers: [static_pid, cirl, designed_simc_pi]}\n"));
  r = cli("validate " + compared.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("3 controller(s)"));

  // The table evaluated through the included fragment and through experiment.yaml, which holds
  // it inline: the same trajectory and summary, byte for byte.
  for (const char* file : {"experiment.yaml", "dead_time_compared.yaml"}) {
    r = cli("evaluate " + (design / file).string() +
            " --controller designed_simc_pi --reps 2 --seed 5 --out " +
            (out_ / (std::string("eval-") + file)).string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  EXPECT_EQ(read_text(out_ / "eval-experiment.yaml" / "trajectory.csv"),
            read_text(out_ / "eval-dead_time_compared.yaml" / "trajectory.csv"));
  auto a = nlohmann::json::parse(read_text(out_ / "eval-experiment.yaml" / "summary.json"));
  auto b = nlohmann::json::parse(read_text(out_ / "eval-dead_time_compared.yaml" / "summary.json"));
  ASSERT_EQ(a["rewards"].size(), 2u) << a.dump();
  for (auto* s : {&a, &b}) {
    s->erase("experiment");  // its name, and the wall time, differ
    s->erase("duration");
  }
  EXPECT_EQ(a.dump(), b.dump());

  // --as must make a name, and not one of the design's own files.
  r = cli("design " + kDeadTime + " --controller static_pid --schedule-on x --grid 1 --into " +
          kDeadTime + " --as experiment --force --out " + design.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--as experiment: experiment.yaml is a file of the design"));
  r = cli("design " + kDeadTime + " --controller static_pid --schedule-on x --grid 1 --into " +
          kDeadTime + " --force --out " + design.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--as"));
}

}  // namespace
