// A plant without derivatives (the CSTR as an FMI 2.0 Co-Simulation FMU, which brings its own
// solver, tests/plants/fmu/models) is refused by nmpc and by the optimal bound when they are set
// up, with the plant's reason: never a solve on NaN sensitivities.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kSource = GAINSCHED_SOURCE_DIR;
const fs::path kCoSimulationFmu = fs::path(GAINSCHED_TEST_FMU_DIR) / "co_simulation_only.fmu";
const std::string kWhy = "the fmu plant runs '" + kCoSimulationFmu.string() +
                         "' as an FMI 2.0 Co-Simulation FMU, which brings its own solver and "
                         "gives no derivatives";

class DerivativeRefusalTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = gs::testing::fresh_test_folder("derivative-refusal"); }
  void TearDown() override { fs::remove_all(dir_); }
  // The paper's static PID experiment on the Co-Simulation CSTR, with `more` YAML.
  std::string experiment_with(const std::string& more) const {
    const fs::path file = dir_ / "experiment.yaml";
    std::ofstream(file) << "include: " << (kSource / "examples/fmu_plant/static_pid.yaml").string()
                        << "\nplant:\n  settings:\n    fmu: " << kCoSimulationFmu.string()
                        << "\n    states: [Ca, Cb, Cc, T, V]\n"
                        << more;
    return file.string();
  }
  fs::path dir_;
};

TEST_F(DerivativeRefusalTest, NmpcRefusesACoSimulationPlantWhenItIsMade) {
  const std::string file =
      experiment_with("controllers:\n  mpc: {plugin: nmpc, settings: {horizon: 10}}\n");
  try {
    Experiment::load(file);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("experiment.yaml:7:33: controllers.mpc.settings: "));
    EXPECT_THAT(e.what(), HasSubstr("nmpc cannot predict this plant: multiple shooting needs the "
                                    "plant's derivatives"));
    EXPECT_THAT(e.what(), HasSubstr(kWhy + " (reported by controller plugin 'nmpc')"));
  }
}

TEST_F(DerivativeRefusalTest, AnalyzeOptimalRefusesACoSimulationPlantBeforeWritingAnything) {
  const std::string file = experiment_with("");
  const auto result = testing::run_shell(std::string(GAINSCHED_CLI) + " analyze optimal " + file +
                                         " --scenario test --out " + (dir_ / "bound").string());
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("the optimal bound cannot be computed for plant 'fmu': "
                                       "multiple shooting needs the plant's derivatives"));
  EXPECT_THAT(result.output, HasSubstr(kWhy));
  EXPECT_FALSE(fs::exists(dir_ / "bound"));
}

TEST_F(DerivativeRefusalTest, ARunWithTheBoundRefusesACoSimulationPlantAtValidation) {
  const std::string file = experiment_with("run: {test_scenarios: [test], optimal_bound: true}\n");
  const auto result = testing::run_shell(std::string(GAINSCHED_CLI) + " validate " + file);
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("run.optimal_bound: the optimal bound cannot be computed "
                                       "for plant 'fmu'"));
  EXPECT_THAT(result.output, HasSubstr(kWhy));
}

}  // namespace
}  // namespace gs
