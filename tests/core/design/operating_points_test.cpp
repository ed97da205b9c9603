// Operating points by inverse steady state on the paper's CSTR: checked against the forward
// steady-state solver, and refused beyond what the inputs can reach.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "design_request.hpp"
#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/design/operating_points.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "reference_pid.hpp"

namespace gs::design {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<Experiment> paper() {
  return Experiment::parse(
      "preset: paper\ncontrollers:\n  pid:\n    plugin: pid\n    settings:\n      " +
          gs::testing::kReferencePidLoops + "\n",
      "operating_points.yaml");
}

DesignRequest request(std::vector<double> grid) {
  DesignRequest r = make_request("pid", "Cb", std::move(grid));
  r.at[std::string("V")] = 100.0;
  return r;
}

TEST(OperatingPoints, InputsFoundGiveTheRequestedSteadyStateThroughTheForwardSolver) {
  const auto experiment = paper();
  const Plant& plant = experiment->plant();
  const auto points = operating_points(*experiment, request({0.1, 0.3, 0.45, 0.6, 0.75, 0.85}));
  ASSERT_EQ(points.size(), 6u);
  SteadyStateOptions options;
  options.interval = 1.0;
  options.tolerance = 1e-12;
  options.max_time = 1e5;
  options.integrator.method = IntegrationMethod::cvode_bdf;
  options.integrator.rtol = 1e-12;
  options.integrator.atol = 1e-14;
  SteadyStateSolver solver(plant, options);
  const std::size_t cb = plant.state_index("Cb");
  const std::size_t v = plant.state_index("V");
  const std::size_t fin = plant.input_index("Fin");
  for (const auto& point : points) {
    ASSERT_TRUE(point.found()) << point.problem;
    // Fin balances Fout, so V stays where it starts: start the forward run at V = 100 from the
    // paper's initial concentrations and temperature, far from the operating point.
    EXPECT_NEAR(point.inputs[fin], 100.0, 1e-12);
    std::vector<double> start = plant.default_initial_state();
    start[v] = 100.0;
    OperatingConditions conditions{point.inputs, {1.0}, experiment->loop().parameters};
    const SteadyState forward = solver.solve(start, conditions);
    ASSERT_TRUE(forward.converged) << forward.problem;
    EXPECT_NEAR(forward.state[cb], point.targets[0], 1e-8);
    EXPECT_NEAR(forward.state[v], 100.0, 1e-8);
  }
}

TEST(OperatingPoints, ARequestBeyondTheReachableMaximumOfCbIsRefusedWithWhereTheBranchEnds) {
  const auto experiment = paper();
  const auto points = operating_points(*experiment, request({0.8, 0.95}));
  ASSERT_EQ(points.size(), 2u);
  ASSERT_TRUE(points[0].found()) << points[0].problem;
  EXPECT_FALSE(points[1].found());
  EXPECT_THAT(points[1].problem, HasSubstr("no operating point with Cb = 0.95, V = 100"));
  EXPECT_THAT(points[1].problem, HasSubstr("the steady-state gain dCb/dTc vanishes"));
  EXPECT_THAT(points[1].problem, HasSubstr("is beyond the largest Cb reachable on this branch"));
}

TEST(OperatingPoints, ASolutionBelowAnInputBoundIsReportedWithTheInputAndBound) {
  const auto experiment = paper();
  // Cb = 0.02 needs the jacket colder than Tc's lower bound of 290 K.
  const auto points = operating_points(*experiment, request({0.02, 0.1}));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_TRUE(points[1].found()) << points[1].problem;
  EXPECT_EQ(points[0].status, OperatingPointStatus::outside_bounds);
  EXPECT_THAT(points[0].problem, HasSubstr("no operating point with Cb = 0.02, V = 100 within "
                                           "bounds: it needs Tc = "));
  EXPECT_THAT(points[0].problem, HasSubstr("below its lower bound 290"));
}

TEST(OperatingPoints, TheJacobianTendsToSingularTowardsTheMaximumOfCb) {
  const auto experiment = paper();
  // At the maximum of Cb over Tc (about 0.8555 at V = 100), [A B; E 0] loses rank: its reciprocal
  // condition number falls as the points approach it.
  const auto points = operating_points(*experiment, request({0.5, 0.8, 0.85, 0.855}));
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    ASSERT_TRUE(points[i + 1].found()) << points[i + 1].problem;
    EXPECT_LT(points[i + 1].reciprocal_condition, points[i].reciprocal_condition);
  }
  EXPECT_LT(points.back().reciprocal_condition, 1e-3);  // 0.0188 at Cb = 0.1
}

TEST(OperatingPoints, BadRequestsAreConfigErrorsNamingTheOption) {
  const auto experiment = paper();
  const auto message = [&](DesignRequest r) {
    try {
      operating_points(*experiment, r);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  DesignRequest no_at = request({0.5});
  no_at.at.clear();
  EXPECT_THAT(message(no_at), HasSubstr("--at V=VALUE is needed"));
  DesignRequest not_a_loop = request({0.5});
  not_a_loop.schedule_on = std::string(1, 'T');
  EXPECT_THAT(message(not_a_loop),
              HasSubstr("--schedule-on T: not a loop of controller 'pid', whose loops control "
                        "Cb, V"));
  EXPECT_THAT(message(request({0.5, 0.4})),
              HasSubstr("--grid: values must increase strictly, found 0.4 after 0.5"));
}

}  // namespace
}  // namespace gs::design
