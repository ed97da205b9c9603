// Loading an experiment file: `include:` layering, the refusals that happen before parsing
// (size) or instead of silence (a second document), and the work loading does, which must grow
// linearly with the file (counted in mapping entries visited, never timed).

#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "base_experiment.hpp"
#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = gs::testing::cleared_test_folder("config-loading");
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
    EXPECT_THAT(e.what(), HasSubstr("two.yaml:2:1: (top level): a second YAML document starts "
                                    "here; an experiment file holds one document"));
  }
}

std::string error_parsing(const std::string& yaml, const std::string& source) {
  try {
    ConfigNode::parse(yaml, source);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << yaml;
  return "";
}

// yaml-cpp 0.7's LoadAll() looped without end on these, one empty document per turn, until the
// machine ran out of memory (shared/reliability-cases-2/00).
TEST(Parse, AStrayCommaFirstIsASyntaxErrorNotAnEndlessLoop) {
  EXPECT_THAT(error_parsing(",", "comma.yaml"),
              HasSubstr("comma.yaml:1:1: YAML syntax error: unexpected ',' where a key, a value "
                        "or the end of the file was expected"));
  EXPECT_THAT(error_parsing("# a comment\n, and a stray line\nname: x\n", "stray.yaml"),
              HasSubstr("stray.yaml:2:1: YAML syntax error: unexpected ','"));
  EXPECT_THAT(error_parsing("a: 1\n---\n,\n", "second.yaml"),
              HasSubstr("second.yaml:2:1: (top level): a second YAML document starts here"));
  EXPECT_THAT(error_parsing("---\n,", "marker.yaml"),
              HasSubstr("marker.yaml:2:1: YAML syntax error: unexpected ','"));
}

TEST_F(Files, AStrayCommaInAnIncludedFileIsRefusedThere) {
  write("comma.yaml", ",");
  const fs::path top = write("top.yaml", "include: comma.yaml\n");
  EXPECT_THAT(error_loading(top), HasSubstr("comma.yaml:1:1: YAML syntax error: unexpected ','"));
}

TEST(Parse, YamlTagsAreRefusedWhereTheyStand) {
  EXPECT_THAT(error_parsing("loop:\n  dt: !!str 0.1\n", "tag.yaml"),
              HasSubstr("tag.yaml:2:7: YAML tag '!!str' is not accepted: an experiment file holds "
                        "plain values"));
  EXPECT_THAT(error_parsing("name: !custom x\n", "custom.yaml"),
              HasSubstr("custom.yaml:1:7: YAML tag '!custom' is not accepted"));
  EXPECT_THAT(error_parsing("loop: !!map {dt: 1}\n", "map.yaml"),
              HasSubstr("map.yaml:1:7: YAML tag '!!map' is not accepted"));
  EXPECT_THAT(error_parsing("steps: [!!int 3]\n", "seq.yaml"),
              HasSubstr("seq.yaml:1:9: YAML tag '!!int' is not accepted"));
  // Quotes, anchors and aliases are not tags.
  const ConfigNode node = ConfigNode::parse("a: &x '1'\nb: *x\nc: \"q\"\n", "plain.yaml");
  EXPECT_EQ(node["b"].as_string(), "1");
  EXPECT_EQ(node["c"].as_string(), "q");
}

TEST_F(Files, IncludesNestAtMostToTheDepthLimit) {
  const auto chain_of = [this](std::size_t depth, const std::string& prefix) {
    write(fmt::format("{}{}.yaml", prefix, depth), "name: bottom\n");
    for (std::size_t level = 0; level < depth; ++level)
      write(fmt::format("{}{}.yaml", prefix, level),
            fmt::format("include: {}{}.yaml\n", prefix, level + 1));
    return folder_ / fmt::format("{}0.yaml", prefix);
  };
  // The top file and limits::include_depth - 1 below it load.
  EXPECT_EQ(ConfigNode::load_file(chain_of(limits::include_depth - 1, "ok"))["name"].as_string(),
            "bottom");
  // 6,000 files overflowed the stack; the refusal comes at the first level past the limit,
  // before the file is opened.
  EXPECT_THAT(error_loading(chain_of(200, "deep")),
              HasSubstr("deep63.yaml:1:10: include: including 'deep64.yaml' would nest includes "
                        "65 deep, more than the limit of 64 (limits::include_depth)"));
}

TEST_F(Files, AnIncludeDiamondIsRefusedAtTheFileLimit) {
  // Each file includes the next one twice: d19.yaml would be read 2^19 times.
  write("d20.yaml", "name: bottom\n");
  for (int level = 0; level < 20; ++level)
    write(fmt::format("d{}.yaml", level),
          fmt::format("include: [d{0}.yaml, d{0}.yaml]\n", level + 1));
  EXPECT_THAT(error_loading(folder_ / "d0.yaml"),
              HasSubstr("would read more than 256 files (limits::included_files), counting a "
                        "file included twice twice"));
  // Four files, each included twice, stay well within it.
  EXPECT_EQ(ConfigNode::load_file(folder_ / "d16.yaml")["name"].as_string(), "bottom");
}

TEST_F(Files, TheBytesOfEveryIncludedFileAddUpToALimit) {
  // Comments: a cheap parse, so only the byte count matters.
  const std::string filler(3 * 1024 * 1024, '#');
  write("c.yaml", "name: c\n" + filler + "\n");
  write("b.yaml", "include: c.yaml\n" + filler + "\n");
  const fs::path top = write("a.yaml", "include: b.yaml\n" + filler + "\n");
  EXPECT_THAT(error_loading(top),
              HasSubstr("c.yaml: reading it brings the experiment and its includes to 9437227 "
                        "bytes, more than the limit of 8388608 bytes (limits::included_bytes)"));
  EXPECT_EQ(ConfigNode::load_file(folder_ / "b.yaml")["name"].as_string(), "c");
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
