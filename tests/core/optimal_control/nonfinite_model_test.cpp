// What NMPC and the optimal bound do with a model that is not finite everywhere, and with
// problems they cannot hold (issue 23, cases 19, 23, 26, 29): a non-finite derivative ends the
// shooting interval at once as a failed evaluation (never 1e8 integrator retries), a failed solve
// names Ipopt's status and what made it fail, the model's own parameters are checked like the
// plant's, and an optimal-bound problem over the size limit is refused before it is built.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "cli_runner.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/optimal_control/shooting_solver.hpp"
#include "gainsched/plant.hpp"
#include "test_folder.hpp"

namespace gs {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

// x' = u - x, u in [-5, 5], with NaN derivatives where x > nan_above or t > nan_after.
class NanRegionPlant final : public Plant {
 public:
  NanRegionPlant(double nan_above, double nan_after) : above_(nan_above), after_(nan_after) {
    declare_state({"x", "1", "output", 0.0});
    declare_input({"u", "1", "input", -5.0, 5.0, 0.0});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double t, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    calls.fetch_add(1, std::memory_order_relaxed);
    dxdt[0] = x[0] > above_ || t > after_ ? std::numeric_limits<double>::quiet_NaN()
                                          : held.inputs[0] - x[0];
  }
  mutable std::atomic<std::size_t> calls{0};

 private:
  double above_;
  double after_;
};

ShootingSettings settings(std::size_t horizon) {
  ShootingSettings s;
  s.horizon = horizon;
  s.dt = 0.1;
  s.controlled_states = {0};
  s.setpoint_error = {1.0};
  s.input_change = {0.01};
  s.integrator.method = IntegrationMethod::dp45;
  s.max_iterations = 50;
  return s;
}

TEST(NonFiniteModel, ANanRegionNearTheSetpointCostsFewDerivativeCallsAndTheSolveBacksOff) {
  // Case 19: Ipopt's first trial points reach x > 1.2; each such interval now fails at once.
  const NanRegionPlant plant(1.2, std::numeric_limits<double>::infinity());
  ShootingSolver solver(plant, settings(10));
  std::fill(solver.setpoints().begin(), solver.setpoints().end(), 1.19);
  solver.guess_constant();
  const SolveOutcome outcome = solver.solve();
  // Before: about 3e7 derivative calls for one such solve.
  EXPECT_LT(plant.calls.load(), 2'000'000U) << outcome.message;
  // The exact Hessian's differenced curvature meets the region too; its interval falls back to
  // the Gauss-Newton block, so the solve does not end at once with Invalid_Number_Detected.
  EXPECT_GT(outcome.iterations, 0U) << outcome.message;
  EXPECT_THAT(outcome.message, ::testing::Not(HasSubstr("Invalid_Number_Detected")));
  if (outcome.status != SolveStatus::solved) {
    EXPECT_THAT(outcome.message, HasSubstr("the plant's derivatives were not finite at t = "));
  }
}

TEST(NonFiniteModel, AFailedSolveNamesIpoptsStatusAndTheNonFiniteDerivative) {
  // NaN from t = 0.15 on, whatever the state: the second interval can never be integrated.
  const NanRegionPlant plant(std::numeric_limits<double>::infinity(), 0.15);
  ShootingSolver solver(plant, settings(3));
  solver.guess_constant();
  const SolveOutcome outcome = solver.solve();
  EXPECT_EQ(outcome.status, SolveStatus::failed);
  EXPECT_THAT(outcome.message,
              AllOf(HasSubstr("Ipopt status "),
                    HasSubstr("; the last failed evaluation: the plant's derivatives were not "
                              "finite at t = "),
                    HasSubstr("x = [0], u = [0] (dx/dt = [nan])")));
  EXPECT_THAT(outcome.message, ::testing::Not(HasSubstr("Ipopt status -")));
  EXPECT_LT(plant.calls.load(), 100'000U);
}

TEST(IpoptStatusText, NamesEveryStatusWithItsMeaning) {
  EXPECT_EQ(ipopt_status_text(-13),
            "Ipopt status Invalid_Number_Detected (-13): a NaN or an infinity in the problem's "
            "functions or derivatives");
  EXPECT_EQ(ipopt_status_text(-102), "Ipopt status Insufficient_Memory (-102): out of memory");
  EXPECT_EQ(ipopt_status_text(0), "Ipopt status Solve_Succeeded (0): solved");
  EXPECT_EQ(ipopt_status_text(-1),
            "Ipopt status Maximum_Iterations_Exceeded (-1): the iteration limit");
  EXPECT_EQ(ipopt_status_text(42), "Ipopt status 42 (not a status this Ipopt declares)");
}

class NmpcRefusalTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = gs::testing::fresh_test_folder("nmpc-refusal"); }
  void TearDown() override { fs::remove_all(dir_); }
  // first_order (x' = (K u - x) / tau) under an nmpc controller with `settings`, and `more`.
  std::string experiment(const std::string& settings, std::size_t steps = 5,
                         const std::string& more = "") const {
    const fs::path file = dir_ / "nmpc.yaml";
    std::ofstream(file) << "plant: {plugin: first_order, parameters: {K: 2.0, tau: 0.5}}\n"
                           "integrator: {method: dp45}\n"
                           "loop: {dt: 0.1, controlled: [x]}\n"
                           "scenarios: {s1: {steps: "
                        << steps
                        << ", setpoints: {x: 1.0}}}\n"
                           "controllers:\n"
                           "  m1: {plugin: nmpc, settings: "
                        << settings << "}\n"
                        << more;
    return file.string();
  }
  static testing::CommandResult cli(const std::string& arguments) {
    return testing::run_shell(std::string(GAINSCHED_CLI) + " " + arguments);
  }
  fs::path dir_;
};

TEST_F(NmpcRefusalTest, AModelParameterThatMakesDxDtNonFiniteIsRefusedAtItsNode) {
  // Case 26: tau 0 is 0/0 at the initial state, as plant.parameters.tau: 0 is refused.
  const auto result = cli("validate " + experiment("{horizon: 3, parameters: {tau: 0.0}}"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output,
              HasSubstr("nmpc.yaml:6:63: controllers.m1.settings.parameters.tau: dx/dt of state "
                        "'x' is "));
  EXPECT_THAT(result.output, HasSubstr("at the initial state under the initial inputs with the "
                                       "model's disturbances and parameters"));
}

TEST_F(NmpcRefusalTest, AModelParameterOfTheWrongKindIsLocatedOnce) {
  // Case 23: the location was printed twice.
  const auto result = cli("validate " + experiment("{horizon: 3, parameters: {tau: .nan}}"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output,
              HasSubstr("nmpc.yaml:6:63: controllers.m1.settings.parameters.tau: expected a "
                        "finite number, found '.nan'"));
  EXPECT_EQ(result.output.find("nmpc.yaml:"), result.output.rfind("nmpc.yaml:")) << result.output;
}

TEST_F(NmpcRefusalTest, AnOptimalBoundOverTheSizeLimitIsRefusedBeforeItIsBuilt) {
  // Case 29: 1 state + 1 input, so steps x 2 variables.
  const std::size_t steps = limits::optimal_bound_variables / 2 + 1;
  const auto result = cli("analyze optimal " + experiment("{horizon: 3}", steps) +
                          " --scenario s1 --out " + (dir_ / "bound").string());
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output,
              HasSubstr("scenario 's1': the optimal bound of sub-episode 0 would be one problem "
                        "of " +
                        std::to_string(steps) + " steps x (1 states + 1 inputs) = " +
                        std::to_string(2 * steps) + " variables, more than the limit of " +
                        std::to_string(limits::optimal_bound_variables) +
                        " (limits::optimal_bound_variables"));
  EXPECT_FALSE(fs::exists(dir_ / "bound"));
}

TEST_F(NmpcRefusalTest, ARunWithTheBoundOverTheSizeLimitIsRefusedAtValidation) {
  const std::size_t steps = limits::optimal_bound_variables / 2 + 1;
  const auto result =
      cli("validate " + experiment("{horizon: 3}", steps,
                                   "run: {controllers: [m1], test_scenarios: [s1], optimal_bound: "
                                   "true}\n"));
  EXPECT_EQ(result.status, 2) << result.output;
  EXPECT_THAT(result.output, AllOf(HasSubstr("run.optimal_bound: "),
                                   HasSubstr("limits::optimal_bound_variables")));
}

}  // namespace
}  // namespace gs
