// A controller plugin that throws in the middle of an episode is reported by name.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

TEST(PluginFault, ThrowingControllerIsReportedWithItsNameAndStep) {
  const std::string yaml = std::string(R"(
preset: paper
plugin_paths: [")") + GAINSCHED_TEST_PLUGIN_DIR +
                           R"("]
controllers:
  flaky:
    plugin: throwing_controller
    settings: {fail_at_step: 7}
)";
  const auto experiment = Experiment::parse(yaml, "fault.yaml");
  ClosedLoop loop(experiment->plant(), experiment->loop(), experiment->integrator(),
                  experiment->create_controller("flaky"));
  try {
    loop.run(experiment->scenario("test"), 0, false);
    FAIL() << "expected a PluginFailure";
  } catch (const PluginFailure& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("controller plugin 'throwing_controller' failed in "
                                               "scenario 'test', sub-episode 0, step 7: division "
                                               "by zero in the policy"));
  }
}

}  // namespace
}  // namespace gs
