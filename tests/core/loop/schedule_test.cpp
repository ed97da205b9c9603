// Step schedules: the three written forms and their refusals.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/schedule.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

StepSchedule parse(const std::string& yaml, std::size_t horizon = 120) {
  return parse_schedule(ConfigNode::parse(yaml, "s.yaml"), horizon);
}

std::string error_of(const std::string& yaml, std::size_t horizon = 120) {
  try {
    parse(yaml, horizon);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for " << yaml;
  return "";
}

TEST(StepSchedule, Constant) {
  const StepSchedule s = parse("0.4");
  EXPECT_EQ(s.at(0), 0.4);
  EXPECT_EQ(s.at(1000), 0.4);
}

TEST(StepSchedule, Blocks) {
  const StepSchedule s = parse("{blocks: [0.075, 0.45, 0.725], block_steps: 40}");
  EXPECT_EQ(s.at(0), 0.075);
  EXPECT_EQ(s.at(39), 0.075);
  EXPECT_EQ(s.at(40), 0.45);
  EXPECT_EQ(s.at(80), 0.725);
  EXPECT_EQ(s.at(118), 0.725);
}

TEST(StepSchedule, Steps) {
  const StepSchedule s = parse("{steps: [0, 71], values: [1.0, 1.75]}");
  EXPECT_EQ(s.at(70), 1.0);
  EXPECT_EQ(s.at(71), 1.75);
}

TEST(StepSchedule, Refusals) {
  EXPECT_THAT(error_of("{steps: [0, 50, 40], values: [1, 2, 3]}"),
              HasSubstr("steps must increase strictly: step 40 follows step 50"));
  EXPECT_THAT(error_of("{steps: [5, 40], values: [1, 2]}"),
              HasSubstr("the first change must be at step 0"));
  EXPECT_THAT(error_of("{steps: [0, 130], values: [1, 2]}"),
              HasSubstr("step 130 is beyond the 120 steps of the episode"));
  EXPECT_THAT(error_of("{steps: [0, 10], values: [1]}"),
              HasSubstr("'steps' has 2 entries but 'values' has 1"));
  EXPECT_THAT(error_of("{blocks: [1, 2, 3, 4], block_steps: 40}"),
              HasSubstr("block 3 would start at step 120, beyond the 120 steps"));
  EXPECT_THAT(error_of("{blocks: [], block_steps: 40}"), HasSubstr("at least one block"));
  EXPECT_THAT(error_of("{blocks: [1], block_steps: 0}"), HasSubstr("positive number of steps"));
  EXPECT_THAT(error_of("{start: 3}"), HasSubstr("needs 'blocks' and 'block_steps', or 'steps'"));
  EXPECT_THAT(error_of("[1, 2]"), HasSubstr("expected a number, {blocks"));
  EXPECT_THAT(error_of("{steps: [], values: []}"), HasSubstr("at least one step"));
}

}  // namespace
}  // namespace gs
