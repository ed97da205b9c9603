// design's warning for an operating point outside a declared constraint
// (operating_point_constraints.cpp): the steady state or the input of a breakpoint beyond a level
// limit, named with the point, the variable, its value and the limit.

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "design_request.hpp"
#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/experiment/experiment.hpp"

namespace gs::design {
namespace {

namespace fs = std::filesystem;

// The first-order example (K = 1: the point x = r has u = r) with `constraints` in its loop.
std::unique_ptr<Experiment> first_order(const std::string& name, const std::string& constraints) {
  const fs::path file =
      fs::temp_directory_path() / fmt::format("gs_design_constraints_{}_{}.yaml", ::getpid(), name);
  std::ofstream(file) << "include: \"" << GAINSCHED_SOURCE_DIR
                      << "/examples/first_order/dead_time.yaml\"\nloop: {constraints: "
                      << constraints << "}\n";
  auto experiment = Experiment::load(file);
  fs::remove(file);
  return experiment;
}

TEST(OperatingPointConstraints, APointOutsideALevelLimitIsNamedWithItsValueAndTheLimit) {
  const auto experiment =
      first_order("outside", "{x: {max: 1.2}, u: {min: 0.6, max_rate: 0.01, type: soft}}");
  const GainScheduleDesign design =
      design_gain_schedule(*experiment, make_request("static_pid", "x", {0.5, 1.0, 1.5}));
  EXPECT_EQ(
      design.constraint_warnings,
      (std::vector<std::string>{
          "operating point x = 0.5: input 'u' = 0.5 is below its min 0.6 (loop.constraints)",
          "operating point x = 1.5: state 'x' = 1.5 is above its max 1.2 (loop.constraints)"}));
}

TEST(OperatingPointConstraints, PointsInsideTheLimitsAndRateLimitsWarnOfNothing) {
  const auto experiment = first_order("inside", "{x: {min: 0.4, max: 1.6}, u: {max_rate: 0.01}}");
  const GainScheduleDesign design =
      design_gain_schedule(*experiment, make_request("static_pid", "x", {0.5, 1.0, 1.5}));
  EXPECT_TRUE(design.constraint_warnings.empty());
}

}  // namespace
}  // namespace gs::design
