// ConfigNode: locations, key paths, layering and scalar conversions.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return "";
}

TEST(ConfigNode, ReadsScalarsAndSequences) {
  const ConfigNode root = ConfigNode::parse("a: 1.5\nb: [1, 2, 3]\nc: yes\nd: text\ne: 7\n", "t");
  EXPECT_DOUBLE_EQ(root["a"].as_double(), 1.5);
  EXPECT_EQ(root["b"].as_doubles(), (std::vector<double>{1, 2, 3}));
  EXPECT_TRUE(root["c"].as_bool());
  EXPECT_EQ(root["d"].as_string(), "text");
  EXPECT_EQ(root["e"].as_size(), 7u);
  EXPECT_EQ(root.get_double("missing", 4.0), 4.0);
}

TEST(ConfigNode, ErrorsCarryFileLineColumnAndPath) {
  const ConfigNode root = ConfigNode::parse("loop:\n  gains:\n    - 1\n    - fast\n", "exp.yaml");
  EXPECT_EQ(error_of([&] { root["loop"]["gains"].as_doubles(); }),
            "exp.yaml:4:7: loop.gains[1]: expected a number, found 'fast'");
  EXPECT_EQ(error_of([&] { root["loop"]["dt"]; }), "exp.yaml:2:3: loop: missing required key 'dt'");
}

// shared/reliability-cases-2/23: a plugin that caught a located refusal and failed again at the
// same node printed "file:l:c: key: file:l:c: key: ...".
TEST(ConfigNode, FailingWithALocatedMessageKeepsOneLocation) {
  const ConfigNode root = ConfigNode::parse("loop:\n  input: [1, 2]\n  name: u\n", "exp.yaml");
  const ConfigNode input = root["loop"]["input"];
  const std::string located = error_of([&] { input.as_string(); });
  EXPECT_EQ(located, "exp.yaml:2:10: loop.input: expected a string, found a sequence");
  EXPECT_EQ(error_of([&] { input.fail(located); }), located);
  EXPECT_EQ(error_of([&] { root["loop"]["name"].fail(located); }), located);
  // A message that only looks located, or names another file, still gets this node's place.
  EXPECT_EQ(error_of([&] { input.fail("exp.yaml:2: a line"); }),
            "exp.yaml:2:10: loop.input: exp.yaml:2: a line");
  EXPECT_EQ(error_of([&] { input.fail("other.yaml:1:1: elsewhere"); }),
            "exp.yaml:2:10: loop.input: other.yaml:1:1: elsewhere");
}

TEST(ConfigNode, RangesArePairsWithLowBelowHigh) {
  const ConfigNode root =
      ConfigNode::parse("a: [-5, 25]\nb: [2, 2]\nc: [1, 2, 3]\nd: 4\n", "r.yaml");
  EXPECT_EQ(root["a"].as_range(), (std::array<double, 2>{-5.0, 25.0}));
  EXPECT_EQ(error_of([&] { root["b"].as_range(); }),
            "r.yaml:2:4: b: expected low < high, found [2, 2]");
  EXPECT_EQ(error_of([&] { root["c"].as_range(); }),
            "r.yaml:3:4: c: expected [low, high], found 3 values");
  EXPECT_THAT(error_of([&] { root["d"].as_range(); }), HasSubstr("expected a sequence of numbers"));
}

TEST(ConfigNode, RefusesNonFiniteNumbers) {
  const ConfigNode root = ConfigNode::parse("a: .nan\nb: .inf\nc: -.inf\n", "t");
  EXPECT_THAT(error_of([&] { root["a"].as_double(); }), HasSubstr("expected a finite number"));
  EXPECT_THAT(error_of([&] { root["b"].as_double(); }), HasSubstr("expected a finite number"));
  EXPECT_THAT(error_of([&] { root["c"].as_double(); }), HasSubstr("expected a finite number"));
}

TEST(ConfigNode, RefusesNegativeAndFractionalCounts) {
  const ConfigNode root = ConfigNode::parse("a: -3\nb: 2.5\n", "t");
  EXPECT_THAT(error_of([&] { root["a"].as_size(); }), HasSubstr("expected a non-negative integer"));
  EXPECT_THAT(error_of([&] { root["b"].as_size(); }),
              HasSubstr("expected an integer, found '2.5'"));
}

TEST(ConfigNode, UnknownKeysSuggestTheNearest) {
  const ConfigNode root = ConfigNode::parse("dt: 1\ncontroled: [x]\n", "exp.yaml");
  EXPECT_EQ(error_of([&] {
              root.allow_only({"dt", "controlled"});
            }),
            "exp.yaml:2:1: controled: unknown key 'controled'; did you mean 'controlled'? (valid "
            "keys: dt, controlled)");
}

TEST(ConfigNode, ChoicesListTheValidValues) {
  const ConfigNode root = ConfigNode::parse("method: cvode_bfd\n", "t");
  EXPECT_THAT(error_of([&] {
                root["method"].as_choice({"cvode_bdf", "dopri5"});
              }),
              HasSubstr("expected one of cvode_bdf, dopri5, found 'cvode_bfd' (did you mean "
                        "'cvode_bdf'?)"));
}

TEST(ConfigNode, SyntaxErrorsNameLineAndColumn) {
  EXPECT_THAT(error_of([] { ConfigNode::parse("a: [1, 2\nb: 3\n", "broken.yaml"); }),
              HasSubstr("broken.yaml:"));
  EXPECT_THAT(error_of([] { ConfigNode::parse("a: [1, 2\nb: 3\n", "broken.yaml"); }),
              HasSubstr("YAML syntax error"));
}

TEST(ConfigNode, MissingFileIsAConfigError) {
  EXPECT_THAT(error_of([] { ConfigNode::load_file("/nonexistent/x.yaml"); }),
              HasSubstr("cannot read experiment file '/nonexistent/x.yaml': no such file"));
}

TEST(ConfigNode, LayeringMergesMapsAndLetsTheUpperLayerWin) {
  const ConfigNode preset =
      ConfigNode::parse("loop: {dt: 1, cost: {a: 1, b: 2}}\nlist: [1, 2]\nonly_preset: 3\n", "p");
  const ConfigNode user = ConfigNode::parse("loop: {cost: {b: 5}}\nlist: [9]\n", "u.yaml");
  const ConfigNode merged = user.layered_over(preset);
  EXPECT_DOUBLE_EQ(merged["loop"]["dt"].as_double(), 1.0);
  EXPECT_DOUBLE_EQ(merged["loop"]["cost"]["a"].as_double(), 1.0);
  EXPECT_DOUBLE_EQ(merged["loop"]["cost"]["b"].as_double(), 5.0);
  EXPECT_EQ(merged["list"].as_doubles(), (std::vector<double>{9}));
  EXPECT_EQ(merged["only_preset"].as_size(), 3u);
  EXPECT_EQ(merged.keys(), (std::vector<std::string>{"loop", "list", "only_preset"}));
  // A value keeps the location of the layer it came from.
  EXPECT_THAT(merged["loop"]["cost"]["b"].location(), HasSubstr("u.yaml:1:"));
  EXPECT_EQ(merged["loop"]["dt"].location().substr(0, 2), "p:");
}

TEST(ConfigNode, ResolvesPathsRelativeToTheFile) {
  const ConfigNode root = ConfigNode::parse("p: x", "/data/experiments/e.yaml");
  EXPECT_EQ(root.resolve_path("plugins"), std::filesystem::path("/data/experiments/plugins"));
  EXPECT_EQ(root.resolve_path("/abs"), std::filesystem::path("/abs"));
}

TEST(NearestName, FindsCloseNamesOnly) {
  EXPECT_EQ(nearest_name("senario", {"scenario", "seed"}), "scenario");
  EXPECT_EQ(nearest_name("xyzzy", {"scenario", "seed"}), "");
}

}  // namespace
}  // namespace gs
