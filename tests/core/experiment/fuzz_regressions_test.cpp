// Inputs the fuzz targets (fuzz/) found to escape as something other than a ConfigError, each
// cut down to a few lines. Every one must now be refused as bad input, with a located message.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

// The paper preset and one PID: a valid file, to which each case adds its one bad line.
constexpr const char* kPaperPid = R"(preset: paper
controllers:
  pid:
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
)";

// The ConfigError's message; a failure for any other outcome, naming the exception's type.
std::string error_of(const std::string& yaml) {
  try {
    Experiment::parse(yaml, "fuzz.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a ConfigError, got " << typeid(e).name() << ": " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << yaml;
  return "";
}

TEST(FuzzRegressions, TheValidBaseFileLoads) {
  EXPECT_NO_THROW(Experiment::parse(kPaperPid, "fuzz.yaml"));
}

// core/src/experiment/config.cpp, ConfigNode::keys(): a key that is a sequence or a mapping made
// yaml-cpp's as<std::string>() throw YAML::TypedBadConversion out of the loader.
TEST(FuzzRegressions, ASequenceAsKeyIsBadInput) {
  const std::string message = error_of(std::string(kPaperPid) + "[a, b]: 1\n");
  EXPECT_THAT(message,
              HasSubstr("fuzz.yaml:9:1: (top level): expected a name as key, found a sequence"));
}

// What fuzz_experiment found, from the paper preset: "Caf" mutated into "&af", which makes the
// mapping after it an anchored key (YAML anchors may contain ':').
TEST(FuzzRegressions, AnAnchoredMappingAsADisturbanceKeyIsBadInput) {
  const std::string message = error_of(std::string(kPaperPid) + R"(scenarios:
  test_disturbance:
    disturbances: {&af: {steps: [0, 71], values: [1.0, 1.75]}}
)");
  EXPECT_THAT(message, HasSubstr("fuzz.yaml:11:20: scenarios.test_disturbance.disturbances: "
                                 "expected a name as key, found a mapping"));
}

TEST(FuzzRegressions, AMappingAsANestedKeyIsBadInput) {
  const std::string message =
      error_of(std::string(kPaperPid) + "simulate:\n  ? {seed: 1}\n  : 2\n");
  EXPECT_THAT(message,
              HasSubstr("fuzz.yaml:10:5: simulate: expected a name as key, found a mapping"));
}

TEST(FuzzRegressions, KeysOfAConfigNodeRefuseNonScalarKeys) {
  const ConfigNode node = ConfigNode::parse("ok: 1\n[x]: 2\n", "keys.yaml");
  try {
    (void)node.keys();
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("keys.yaml:2:1: (top level): expected a name as key"));
  }
  // A null key keeps reading as "null", as before.
  EXPECT_EQ(ConfigNode::parse("~: 1\n", "keys.yaml").keys(), std::vector<std::string>{"null"});
}

// The committed inputs of fuzz/regressions/experiment/, which scripts/fuzz.sh also runs first:
// each is refused as bad input (a ConfigError), none hangs or escapes. At least the four of
// shared/reliability-cases-2/00 and the tag must be there, so the folder cannot go missing.
TEST(FuzzRegressions, EveryCommittedExperimentInputIsRefusedAsBadInput) {
  const std::filesystem::path folder =
      std::filesystem::path(GAINSCHED_SOURCE_DIR) / "fuzz" / "regressions" / "experiment";
  std::size_t inputs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    SCOPED_TRACE(entry.path().string());
    EXPECT_THAT(error_of(text.str()), HasSubstr("fuzz.yaml:"));
    ++inputs;
  }
  EXPECT_GE(inputs, 4U);
}

}  // namespace
}  // namespace gs
