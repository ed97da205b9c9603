// Local models: B = df/du against the four-tank's analytic derivative, and the FOPTD fit of a
// first order behind the loop's dead time, whose SIMC gains are the textbook's.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "design_request.hpp"
#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/design/local_model.hpp"
#include "gainsched/engine/experiment/experiment.hpp"

namespace gs::design {
namespace {

TEST(LocalModel, InputJacobianOfTheFourTankMatchesItsAnalyticDerivative) {
  const auto experiment = Experiment::parse(R"(plant: {plugin: four_tank}
loop:
  dt: 10
  controlled: [h1, h2]
scenarios:
  s: {steps: 2, setpoints: {h1: 0.1, h2: 0.1}}
controllers:
  c: {plugin: pid, settings: {loops: [{measured: h1, input: v1, kp: 1, tau_i: 10, tau_d: 0}]}}
)",
                                            "four_tank.yaml");
  const Plant& plant = experiment->plant();
  OperatingConditions at{{3.0, 5.0}, plant.nominal_disturbances(), plant.default_parameters()};
  const LinearModel model = linearise(plant, plant.default_initial_state(), at);
  const auto p = [&](const char* name) { return at.parameters[plant.parameter_index(name)]; };
  // dh1/dt gains gamma1 k1 v1 / A1, dh4/dt (1 - gamma1) k1 v1 / A4; pump 2 likewise into
  // tanks 2 and 3.
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(4, 2);
  expected(0, 0) = p("gamma1") * p("k1") / p("A1");
  expected(3, 0) = (1.0 - p("gamma1")) * p("k1") / p("A4");
  expected(1, 1) = p("gamma2") * p("k2") / p("A2");
  expected(2, 1) = (1.0 - p("gamma2")) * p("k2") / p("A3");
  ASSERT_EQ(model.b.rows(), 4);
  ASSERT_EQ(model.b.cols(), 2);
  for (Eigen::Index i = 0; i < 4; ++i) {
    for (Eigen::Index j = 0; j < 2; ++j) {
      EXPECT_NEAR(model.b(i, j), expected(i, j), 1e-9 * expected.cwiseAbs().maxCoeff())
          << "B(" << i << ", " << j << ")";
    }
  }
}

std::unique_ptr<Experiment> first_order_with_dead_time() {
  // K = 2, tau = 1.5, three steps of dead time at dt = 0.1 (theta = 0.3).
  return Experiment::parse(R"(plant: {plugin: first_order, parameters: {K: 2.0, tau: 1.5}}
integrator: {method: dp45, rtol: 1.0e-10, atol: 1.0e-10}
loop:
  dt: 0.1
  controlled: [x]
  input_delay: {u: 3}
scenarios:
  s: {steps: 2, setpoints: {x: 1.0}}
controllers:
  pid:
    plugin: pid
    settings:
      loops: [{measured: x, input: u, kp: 1, tau_i: 1, tau_d: 0,
               bounds: {kp: [0, 3], tau_i: [0.05, 3], tau_d: [0, 0.5]}}]
)",
                           "first_order.yaml");
}

TEST(LocalModel, FoptdFitOfAFirstOrderBehindADeadTimeRecoversKTauAndTheta) {
  const auto experiment = first_order_with_dead_time();
  const DesignRequest request = make_request("pid", "x", {-1.0, 0.5, 2.0});
  const GainScheduleDesign design = design_gain_schedule(*experiment, request);
  ASSERT_EQ(design.breakpoints.size(), 3u);
  for (const auto& point : design.points) {
    ASSERT_EQ(point.loops.size(), 1u);
    const LoopDesign& loop = point.loops[0];
    EXPECT_EQ(loop.model.kind, ResponseKind::self_regulating);
    EXPECT_NEAR(loop.model.gain, 2.0, 1e-9);
    EXPECT_NEAR(loop.model.time_constant, 1.5, 1e-9);
    EXPECT_NEAR(loop.model.dead_time, 0.0, 1e-9);  // the plant's own: none
    // The loop's three steps and half a sample for the hold: theta = 0.3 + 0.05.
    EXPECT_NEAR(loop.dead_time, 0.35, 1e-9);
    EXPECT_LT(loop.model.fit_error, 1e-9);
    // SIMC PI, tau_c = theta: kp = tau / (K (tau_c + theta)) = 1.5 / (2 * 0.7),
    // tau_i = min(tau, 4 (tau_c + theta)) = min(1.5, 2.8).
    EXPECT_NEAR(loop.written.kp, 1.0714285714285714, 1e-9);
    EXPECT_NEAR(loop.written.tau_i, 1.5, 1e-9);
    EXPECT_EQ(loop.written.tau_d, 0.0);
    EXPECT_TRUE(loop.check.ran) << loop.check.problem;
    EXPECT_LT(std::abs(loop.check.final_error), 1e-3);
  }
}

TEST(LocalModel, TheNonlinearStepResponseGivesTheSameFirstOrderToItsSampling) {
  const auto experiment = first_order_with_dead_time();
  DesignRequest request = make_request("pid", "x", {0.5});
  request.nonlinear_response = true;
  const GainScheduleDesign design = design_gain_schedule(*experiment, request);
  const LoopDesign& loop = design.points.at(0).loops.at(0);
  // 2000 samples over 45 time units, interpolated linearly: about 1e-3 of tau.
  EXPECT_NEAR(loop.model.gain, 2.0, 1e-6);
  EXPECT_NEAR(loop.model.time_constant, 1.5, 5e-3);
  EXPECT_NEAR(loop.model.dead_time, 0.0, 5e-3);
}

TEST(LocalModel, AnIntegratingResponseIsFittedByItsRateAndDelay) {
  // dV/dt = Fin - Fout on the paper's CSTR: rate 1 per unit of Fin, no lag.
  LinearModel model;
  model.a = Eigen::MatrixXd::Zero(1, 1);
  model.b = Eigen::MatrixXd::Constant(1, 1, 1.0);
  const ProcessModel fitted = fit_process_model(linear_step_response(model, 0, 0, 10.0));
  EXPECT_EQ(fitted.kind, ResponseKind::integrating);
  EXPECT_NEAR(fitted.gain, 1.0, 1e-12);
  EXPECT_NEAR(fitted.dead_time, 0.0, 1e-12);
}

}  // namespace
}  // namespace gs::design
