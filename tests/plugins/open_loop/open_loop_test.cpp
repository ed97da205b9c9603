// The open_loop controller's input sequence (issue 23, cases 11, 17, 18, 23): its CSV is checked
// before it is opened (what it is, how large), read per RFC 4180 (what gainsched writes it reads
// back), its values parsed strictly; and an input-free plant runs with `inputs: {}`, the explicit
// "no controller", and with a one-line CSV (which divided by zero in the factory).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_runner.hpp"
#include "gainsched/limits.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

class OpenLoopTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = gs::testing::fresh_test_folder("open-loop"); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  // An experiment on `plant` (a plugin name, or a whole `plant:` mapping) whose controller r is
  // open_loop with `inputs`.
  std::string experiment(const std::string& inputs, const std::string& plant = "first_order",
                         const std::string& controlled = "x") const {
    return write("o.yaml",
                 std::string("plugin_paths: [\"") + GAINSCHED_TEST_PLUGIN_DIR +
                     "\"]\nplant: " + (plant.front() == '{' ? plant : "{plugin: " + plant + "}") +
                     "\nintegrator: {method: dp45, rtol: 1.0e-10, atol: 1.0e-12}\n"
                     "loop: {dt: 0.1, controlled: [" +
                     controlled + "]}\nscenarios: {s1: {steps: 10, setpoints: {" + controlled +
                     ": 1.0}}}\ncontrollers: {r: {plugin: open_loop, settings: "
                     "{inputs: " +
                     inputs + "}}}\n");
  }
  testing::CommandResult cli(const std::string& arguments) const {
    // timeout: a FIFO that blocked open() would hang the test instead of failing it.
    return testing::run_shell("cd '" + dir_.string() + "' && timeout 60 " + GAINSCHED_CLI + " " +
                              arguments);
  }
  fs::path dir_;
};

// --- case 11: what the file is, and its size, before it is opened

TEST_F(OpenLoopTest, ADeviceIsRefusedAsNotARegularFileWithoutReadingIt) {
  const auto result = cli("validate " + experiment("/dev/zero"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output,
              HasSubstr("controllers.r.settings.inputs: cannot read input sequence '/dev/zero': "
                        "not a regular file"));
}

TEST_F(OpenLoopTest, AFifoIsRefusedWithoutBlockingInOpen) {
  ASSERT_EQ(::mkfifo((dir_ / "inputs.fifo").c_str(), 0600), 0);
  const auto result = cli("validate " + experiment("inputs.fifo"));
  EXPECT_EQ(result.status, 2) << result.output;  // 124 if timeout had to end it
  EXPECT_THAT(result.output, HasSubstr("inputs.fifo': not a regular file"));
}

TEST_F(OpenLoopTest, AFolderIsRefusedAsAFolder) {
  fs::create_directories(dir_ / "folder");
  const auto result = cli("validate " + experiment("folder"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, AllOf(HasSubstr("cannot read input sequence '"),
                                   HasSubstr("folder': it is a folder")));
}

TEST_F(OpenLoopTest, AFileOverTheSizeLimitIsRefusedNamingTheLimitBeforeItIsRead) {
  // Sparse: the size is refused from stat(), so no byte of it is ever read.
  { std::ofstream(dir_ / "big.csv") << "step,u\n"; }
  fs::resize_file(dir_ / "big.csv", limits::data_file_bytes + 1);
  const auto result = cli("validate " + experiment("big.csv"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(
      result.output,
      HasSubstr("big.csv' is " + std::to_string(limits::data_file_bytes + 1) +
                " bytes, more than the limit of " + std::to_string(limits::data_file_bytes) +
                " bytes (limits::data_file_bytes)"));
}

// --- case 17: values as strict as inline ones

TEST_F(OpenLoopTest, NonFiniteOrNonDecimalValuesAreRefusedWithFileAndLine) {
  for (const std::string value : {"nan", "inf", "-inf", "1e999", "0x10", " 1", "1,5"}) {
    write("in.csv", "step,u\n0,0.5\n1," + (value == "1,5" ? std::string("\"1,5\"") : value) + "\n");
    const auto result = cli("validate " + experiment("in.csv"));
    EXPECT_EQ(result.status, 2) << value << ": " << result.output;
    EXPECT_THAT(result.output,
                HasSubstr("in.csv:3: column 'u': '" + value + "' is not a finite decimal number"))
        << value;
  }
}

TEST_F(OpenLoopTest, DecimalValuesInEveryWrittenFormAreRead) {
  write("in.csv", "step,u\r\n0,+1.5\r\n1,-2e-1\r\n2,.25\r\n3,1E0\r\n4,1e-999\r\n");
  const auto result = cli("simulate " + experiment("in.csv") + " --noise off --out sim");
  EXPECT_EQ(result.status, 0) << result.output;
}

// --- case 18: RFC 4180, so gainsched reads back what it writes

TEST_F(OpenLoopTest, ATrajectoryWithAQuotedInputNameIsReplayedToTheSameCost) {
  const std::string plant = "{plugin: named_by_settings, settings: {input: \"u,1\"}}";
  const std::string held = experiment("{\"u,1\": [0.5, 1.0, 0.75]}", plant);
  const auto first = cli("simulate " + held + " --noise off --out first");
  ASSERT_EQ(first.status, 0) << first.output;
  const std::string written = testing::read_text(dir_ / "first" / "trajectory.csv");
  ASSERT_THAT(written.substr(0, written.find('\n')), HasSubstr(",\"u,1\","));
  const auto replay =
      cli("simulate " + experiment("first/trajectory.csv", plant) + " --noise off --out replayed");
  ASSERT_EQ(replay.status, 0) << replay.output;
  EXPECT_EQ(testing::read_text(dir_ / "replayed" / "trajectory.csv"), written);
}

TEST_F(OpenLoopTest, QuotedFieldsWithDoubledQuotesAndLineBreaksAreOneField) {
  const std::string plant = "{plugin: named_by_settings, settings: {input: \"u,1\"}}";
  write("in.csv",
        "\"step\",\"u,1\",\"a \"\"note\"\"\nover two lines\"\r\n0,0.5,x\r\n1,\"1.5\",\"y, "
        "\"\"z\"\"\"\r\n");
  const auto result = cli("simulate " + experiment("in.csv", plant) + " --noise off --out sim");
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_THAT(testing::read_text(dir_ / "sim" / "trajectory.csv"), HasSubstr(",1.5,"));
}

TEST_F(OpenLoopTest, AMalformedQuoteIsRefusedWithItsLine) {
  write("in.csv", "step,u\n0,1\n1,1\"5\n");
  auto result = cli("validate " + experiment("in.csv"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("in.csv:3: a '\"' inside unquoted field 2"));
  write("in.csv", "step,u\n0,\"1\n");
  result = cli("validate " + experiment("in.csv"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("in.csv:2: the quoted field that opens on this line never "
                                       "ends"));
}

TEST_F(OpenLoopTest, ARowWithTooFewFieldsIsRefused) {
  write("in.csv", "step,u,note\n0,1\n");
  const auto result = cli("validate " + experiment("in.csv"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("in.csv:2: 2 fields, expected 3 as the header has"));
}

// --- case 23: one location prefix

TEST_F(OpenLoopTest, AWrongKindOfValueIsLocatedOnce) {
  const auto result = cli("validate " + experiment("[1, 2]"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output,
              HasSubstr("o.yaml:6:57: controllers.r.settings.inputs: expected a CSV file name or "
                        "a mapping from input names to lists of values, found a sequence"));
  EXPECT_EQ(result.output.find("o.yaml:"), result.output.rfind("o.yaml:")) << result.output;
}

// --- an input-free plant: the explicit "no controller"

TEST_F(OpenLoopTest, AnInputFreePlantRunsWithEmptyInputsAndFollowsItsFreeResponse) {
  const auto result = cli("simulate " + experiment("{}", "input_free") + " --noise off --out free");
  ASSERT_EQ(result.status, 0) << result.output;
  std::istringstream trajectory(testing::read_text(dir_ / "free" / "trajectory.csv"));
  std::string line;
  std::getline(trajectory, line);
  EXPECT_EQ(line.rfind("sub_episode,step,time [s],x_sp,x,", 0), 0U) << line;
  std::size_t rows = 0;
  while (std::getline(trajectory, line)) {
    std::vector<std::string> fields;
    std::istringstream row(line);
    for (std::string field; std::getline(row, field, ',');)
      fields.push_back(field);
    ASSERT_GE(fields.size(), 5U) << line;
    // The row of step k (at t = k dt) holds the state after it: exp(-(t + dt)).
    EXPECT_NEAR(std::stod(fields[4]), std::exp(-(std::stod(fields[2]) + 0.1)), 1e-8) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 10U);
}

TEST_F(OpenLoopTest, AnInputFreePlantRunsFromAOneLineCsvWithoutDividingByZero) {
  write("steps.csv", "step\n0\n");
  const auto result =
      cli("simulate " + experiment("steps.csv", "input_free") + " --noise off --out free");
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("r on s1 (10 steps, noise off)"));
}

TEST_F(OpenLoopTest, EmptyInputsForAPlantWithInputsAreRefusedNamingTheInput) {
  const auto result = cli("validate " + experiment("{}"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("controllers.r.settings.inputs: no values for input 'u'"));
}

TEST_F(OpenLoopTest, TheOptimalBoundOfAnInputFreePlantIsRefusedPointingToSimulate) {
  const auto result = cli("analyze optimal " + experiment("{}", "input_free") + " --out bound");
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("it has no input to optimise"));
  EXPECT_FALSE(fs::exists(dir_ / "bound"));
}

}  // namespace
}  // namespace gs
