// The optimal bound within the experiment's constraints (optimal_bound.hpp), on the first_order
// plant (x' = (K u - x) / tau, K = 2, tau = 0.5, dt = 0.1): a setpoint of 3 above a limit on x.
// The bound's trajectory is the replay of its inputs by the open_loop controller
// (PrescribedInputs through a ClosedLoop), so what it violates is what a replay violates.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "first_order_nmpc.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/optimal_control/optimal_bound.hpp"

namespace gs {
namespace {

std::unique_ptr<Experiment> experiment(const std::string& constraints,
                                       const std::string& scenario_constraints = "{}") {
  return Experiment::parse(testing::first_order_nmpc_experiment(constraints, R"(scenarios:
  step: {steps: 20, setpoints: {x: 3.0}, constraints: )" + scenario_constraints + R"(}
controllers:
  hold: {plugin: open_loop, settings: {inputs: {u: [0.0]}}}
)"),
                           "bound.yaml");
}

double largest(const Trajectory& t, const std::string& column) {
  double value = -1e300;
  for (std::size_t k = 0; k < t.rows(); ++k)
    value = std::max(value, t.at(k, t.column(column)));
  return value;
}

TEST(ConstrainedBound, IsNoLowerAndItsReplayViolatesNothing) {
  const auto free_experiment = experiment("{}");
  const OptimalBound free = optimal_bound(*free_experiment, free_experiment->scenario("step"));
  EXPECT_GT(largest(free.trajectory, "x"), 2.5 * 1.01) << "unconstrained, the limit is crossed";
  for (const std::string type : {"hard", "soft"}) {
    SCOPED_TRACE(type);
    const auto limited = experiment("{x: {max: 2.5, type: " + type + "}}");
    const OptimalBound bound = optimal_bound(*limited, limited->scenario("step"));
    EXPECT_GE(bound.cost.total_cost, free.cost.total_cost);
    // Within Ipopt's bound relaxation, 1e-8 relative, and the replay's integration.
    EXPECT_LE(largest(bound.trajectory, "x"), 2.5 * (1.0 + 1e-7));
    EXPECT_GT(largest(bound.trajectory, "x"), 2.5 - 1e-4) << "the limit binds";
  }
}

TEST(ConstrainedBound, HonoursTheScenariosOwnLimitAndARateLimit) {
  const auto limited = experiment("{x: {max: 2.5}, u: {max_rate: 0.6}}", "{x: {max: 2.0}}");
  const OptimalBound bound = optimal_bound(*limited, limited->scenario("step"));
  EXPECT_LE(largest(bound.trajectory, "x"), 2.0 * (1.0 + 1e-7));
  EXPECT_GT(largest(bound.trajectory, "x"), 2.0 - 1e-4);
  const std::vector<double>& u = bound.inputs.sub_episodes.at(0);
  double before = 0.0;  // the nominal input
  double move = 0.0;
  for (const double value : u) {
    move = std::max(move, std::abs(value - before));
    before = value;
  }
  EXPECT_LE(move, 0.6 + 1e-7);
  EXPECT_GT(move, 0.6 - 1e-4) << "the rate limit binds";
}

// trajectory.csv of `analyze optimal` has simulate's margin columns: margin_<var> of the level
// limits, rate_margin_<var> of a rate limit, signed (positive inside), of each row's own values.
TEST(ConstrainedBound, ItsTrajectoryHasTheMarginColumnsOfSimulate) {
  const auto limited = experiment("{x: {max: 2.5}, u: {max_rate: 0.6}}", "{x: {max: 2.0}}");
  const OptimalBound bound = optimal_bound(*limited, limited->scenario("step"));
  const Trajectory& t = bound.trajectory;
  const std::vector<std::string>& columns = t.columns();
  ASSERT_GE(columns.size(), 2u);
  EXPECT_EQ(columns[columns.size() - 2], "margin_x");
  EXPECT_EQ(columns.back(), "rate_margin_u");
  double before = 0.0;  // the nominal input, u_{-1}
  for (std::size_t k = 0; k < t.rows(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(t.at(k, t.column("margin_x")), 2.0 - t.at(k, t.column("x")));
    const double u = t.at(k, t.column("u"));
    // Of the move requested, which the loop clips to the limit: Ipopt meets it to 1e-8.
    EXPECT_NEAR(t.at(k, t.column("rate_margin_u")), 0.6 - std::abs(u - before), 1e-7);
    before = u;
  }
}

}  // namespace
}  // namespace gs
