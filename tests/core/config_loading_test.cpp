// Loading an experiment file: `include:` layering, the refusals that happen before parsing
// (size) or instead of silence (a second document), and the work loading does, which must grow
// linearly with the file (counted in mapping entries visited, never timed).

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "base_experiment.hpp"
#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/experiment.hpp"
#include "gainsched/limits.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("gainsched-config-loading-" +
               std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(folder_);
    fs::create_directories(folder_ / "presets");
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path file = folder_ / name;
    std::ofstream(file, std::ios::binary) << text;
    return file;
  }
  std::string error_loading(const fs::path& file) {
    try {
      ConfigNode::load_file(file);
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected a ConfigError loading " << file;
    return "";
  }
  fs::path folder_;
};

TEST_F(Files, IncludeLayersTheIncludingFileOverTheIncludedOnes) {
  write("presets/plant.yaml",
        "plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}\n"
        "loop: {dt: 0.2}\n");
  write("presets/loop.yaml", "loop: {dt: 0.3, controlled: [x]}\nname: from_loop\n");
  const fs::path top = write("top.yaml",
                             "include: [presets/plant.yaml, presets/loop.yaml]\n"
                             "plant: {parameters: {tau: 0.25}}\nname: top\n");
  const ConfigNode node = ConfigNode::load_file(top);
  EXPECT_EQ(node["name"].as_string(), "top");                    // the file over both
  EXPECT_EQ(node["loop"]["dt"].as_double(), 0.3);                // the later over the earlier
  EXPECT_EQ(node["plant"]["parameters"]["K"].as_double(), 2.0);  // merged key by key
  EXPECT_EQ(node["plant"]["parameters"]["tau"].as_double(), 0.25);
  EXPECT_EQ(node["plant"]["parameters"]["K"].location(),
            (folder_ / "presets/plant.yaml").string() + ":1:46");
}

TEST_F(Files, IncludesNestAndAreRelativeToTheIncludingFile) {
  write("presets/base.yaml", testing::kBaseExperiment);
  write("presets/quick.yaml", "include: base.yaml\nrun: {seeds: 1}\n");
  const fs::path top = write("top.yaml", "include: presets/quick.yaml\nname: nested\n");
  const auto experiment = Experiment::load(top);
  EXPECT_EQ(experiment->name(), "nested");
  EXPECT_EQ(experiment->document()["run"]["seeds"].as_size(), 1u);
  EXPECT_EQ(experiment->document()["run"]["reps"].as_size(), 3u);
}

TEST_F(Files, AnIncludeCycleIsRefusedWithTheChain) {
  write("a.yaml", "include: b.yaml\nname: a\n");
  write("b.yaml", "include: [a.yaml]\n");
  const std::string message = error_loading(folder_ / "a.yaml");
  EXPECT_THAT(message, HasSubstr("b.yaml:1:11: include[0]: including 'a.yaml' makes a cycle: "));
  EXPECT_THAT(message, HasSubstr("a.yaml -> " + (folder_ / "b.yaml").string() + " -> " +
                                 (folder_ / "a.yaml").string()));
}

TEST_F(Files, AMissingIncludeIsRefusedWithTheChain) {
  write("a.yaml", "include: b.yaml\n");
  write("b.yaml", "include: missing.yaml\n");
  const std::string message = error_loading(folder_ / "a.yaml");
  EXPECT_THAT(message, HasSubstr("b.yaml:1:10: include: included file '" +
                                 (folder_ / "missing.yaml").string() +
                                 "' does not exist "
                                 "(include chain: "));
  EXPECT_THAT(message, HasSubstr("b.yaml -> " + (folder_ / "missing.yaml").string() + ")"));
}

TEST_F(Files, AFileAboveTheSizeLimitIsRefusedBeforeParsing) {
  // Not valid YAML at all: a refusal about the syntax would mean it was parsed.
  const fs::path big = write("big.yaml", std::string(limits::experiment_file_bytes + 1, '['));
  EXPECT_EQ(error_loading(big),
            "experiment file '" + big.string() +
                "' is 4194305 bytes, more "
                "than the limit of 4194304 bytes (limits::experiment_file_bytes)");
}

TEST_F(Files, AnIncludedFileMustBeARegularFile) {
  const fs::path top = write("top.yaml", "include: /dev/zero\n");
  EXPECT_THAT(error_loading(top),
              HasSubstr("include: included file '/dev/zero' is not a regular file"));
}

TEST(Parse, ASecondDocumentIsRefused) {
  try {
    ConfigNode::parse("a: 1\n---\nb: 2\n", "two.yaml");
    ADD_FAILURE() << "accepted two documents";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("two.yaml:3:1: (top level): a second YAML document starts "
                                    "here; an experiment file holds one document"));
  }
}

TEST(Parse, OneDocumentWithItsMarkersIsAccepted) {
  EXPECT_EQ(ConfigNode::parse("---\na: 1\n...\n", "one.yaml")["a"].as_int(), 1);
}

/// The base experiment with `count` more scenarios.
std::string with_scenarios(std::size_t count) {
  std::string scenarios;
  for (std::size_t i = 0; i < count; ++i)
    scenarios += "  g" + std::to_string(i) +
                 ":\n    steps: 10\n    setpoints: {x: " + std::to_string(i % 7) + "}\n";
  return testing::base_with("scenarios:\n", "scenarios:\n" + scenarios);
}

std::uint64_t work_to_load(const std::string& yaml) {
  const std::uint64_t before = config_entries_visited();
  Experiment::parse(yaml, "many.yaml");
  return config_entries_visited() - before;
}

TEST(LoadingWork, GrowsLinearlyWithTheNumberOfScenarios) {
  // Case 16: 20,000 scenarios took 108 s to validate, each scenario's lookup passing over all
  // the others. Ten times the scenarios must be at most about ten times the work.
  const std::uint64_t small = work_to_load(with_scenarios(300));
  const std::uint64_t large = work_to_load(with_scenarios(3000));
  ASSERT_GT(small, 300u);
  EXPECT_LE(static_cast<double>(large), 10.5 * static_cast<double>(small))
      << "300 scenarios: " << small << " entries visited, 3000: " << large;
}

TEST(LoadingWork, AboveTheScenarioLimitIsRefused) {
  try {
    Experiment::parse(with_scenarios(limits::scenarios), "many.yaml");
    ADD_FAILURE() << "accepted more scenarios than the limit";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenarios: 20002 scenarios is more than the limit of 20000 "
                                    "(limits::scenarios)"));
  }
}

}  // namespace
}  // namespace gs
