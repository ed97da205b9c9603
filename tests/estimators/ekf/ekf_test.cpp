// The `ekf` estimator: on a linear plant it is the discrete Kalman filter (its gain converges to
// the one of the DARE solution, solved here independently), its augmented disturbance converges
// to a step the plant took, an unobservable augmentation is refused naming the direction, its
// settings are refused where they are wrong, and it passes the estimator conformance checks.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/estimator.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin_loader.hpp"
#include "gainsched/testing/estimator_conformance.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

// dx/dt = A x + B u with A = [[a, b], [0, c]], B = [0, 1]: Phi = exp(A dt) in closed form.
constexpr double kA = -1.0, kB = 0.5, kC = -2.0;

class LinearPlant final : public Plant {
 public:
  LinearPlant() {
    declare_state({.name = "x1", .unit = "1", .description = "", .initial = 0.0});
    declare_state({.name = "x2", .unit = "1", .description = "", .initial = 0.0});
    declare_input({.name = "u", .unit = "1", .description = "", .lower = -5.0, .upper = 5.0});
  }
  std::string_view time_unit() const override { return "s"; }
  void derivatives(double, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override {
    dxdt[0] = kA * x[0] + kB * x[1];
    dxdt[1] = kC * x[1] + held.inputs[0];
  }
  bool has_jacobian() const override { return true; }
  void jacobian(double, std::span<const double>, const PlantInputs&,
                std::span<double> j) const override {
    j[0] = kA;
    j[1] = 0.0;
    j[2] = kB;
    j[3] = kC;
  }
};

class EkfTest : public ::testing::Test {
 protected:
  PluginPtr<Estimator> make(const Plant& plant, const std::string& yaml,
                            const MeasurementModel& measured, double dt) {
    settings_ = ConfigNode::parse(yaml, "ekf.yaml");
    loop_.dt = dt;
    return loader_.create_estimator(
        "ekf", EstimatorArgs{settings_, plant, loop_, measured, nullptr, &integrator_});
  }
  PluginPtr<Plant> first_order() { return loader_.create_plant("first_order", PlantArgs{empty_}); }

  ConfigNode empty_ = ConfigNode::parse("{}", "test");
  ConfigNode settings_ = empty_;
  ControlLoop loop_;
  IntegratorSettings integrator_{
      .method = IntegrationMethod::cvode_bdf, .rtol = 1e-12, .atol = 1e-12, .max_steps = 50000};
  PluginLoader loader_;
};

TEST_F(EkfTest, IsListedAsAnEstimatorPlugin) {
  const auto info = loader_.find(PluginKind::estimator, "ekf");
  EXPECT_EQ(info.name, "ekf");
  EXPECT_STREQ(plugin_kind_name(info.kind), "estimator");
}

TEST_F(EkfTest, GainOfALinearPlantConvergesToTheDareSolution) {
  const LinearPlant plant;
  const double dt = 0.1;
  const double q1 = 0.01, q2 = 0.02, r = 0.1, p0 = 1.0;
  auto ekf = make(plant,
                  "process_noise: {x1: 0.01, x2: 0.02}\n"
                  "measurement_noise: {x1: 0.1}\n"
                  "initial_std: {x1: 1.0, x2: 1.0}\n",
                  MeasurementModel{{0}, {0.1}}, dt);

  // The DARE of the prior covariance, by fixed-point iteration of the Riccati recursion.
  Eigen::Matrix2d phi;
  const double ea = std::exp(kA * dt), ec = std::exp(kC * dt);
  phi << ea, kB * (ea - ec) / (kA - kC), 0.0, ec;
  const Eigen::RowVector2d h(1.0, 0.0);
  const Eigen::Matrix2d q = Eigen::Vector2d(q1 * q1, q2 * q2).asDiagonal();
  Eigen::Matrix2d p = p0 * p0 * Eigen::Matrix2d::Identity();
  for (int k = 0; k < 100000; ++k) {
    const Eigen::Vector2d gain = p * h.transpose() / (h * p * h.transpose() + r * r);
    const Eigen::Matrix2d next = phi * (p - gain * h * p) * phi.transpose() + q;
    if ((next - p).cwiseAbs().maxCoeff() < 1e-17) {
      p = next;
      break;
    }
    p = next;
  }
  const Eigen::Vector2d dare_gain = p * h.transpose() / (h * p * h.transpose() + r * r);

  ekf->reset(std::vector<double>{0.0, 0.0}, 1);
  const std::vector<double> u{1.0};
  for (int k = 0; k < 300; ++k) {
    ekf->update(std::vector<double>{std::sin(0.1 * k)});
    ekf->predict(k * dt, u);
  }
  // The prior covariance, and the gain the next update applies: an innovation of 1 moves the
  // estimate by K.
  const auto cov = ekf->covariance();
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(cov[static_cast<std::size_t>(i)], p.data()[i], 1e-8 * p.norm()) << "entry " << i;
  const std::vector<double> before(ekf->estimate().begin(), ekf->estimate().end());
  ekf->update(std::vector<double>{before[0] + 1.0});
  const auto after = ekf->estimate();
  EXPECT_NEAR(after[0] - before[0], dare_gain[0], 1e-8);
  EXPECT_NEAR(after[1] - before[1], dare_gain[1], 1e-8);
  // A nontrivial gain: not the limits 0 or 1.
  EXPECT_GT(dare_gain[0], 0.01);
  EXPECT_LT(dare_gain[0], 0.95);
}

// The first-order plant's load disturbance steps from 0 to 0.5 at step 20 while only x is
// measured, without noise: the random-walk state d follows it, and from the 13th measurement after
// the step on (measured: the 11th) the estimates of d and x stay within 1e-6 of the truth.
TEST_F(EkfTest, AugmentedDisturbanceConvergesToAnUnmeasuredStep) {
  const auto plant = first_order();
  const double dt = 0.1;
  // d's sensitivity comes from difference quotients, whose rounding (about 1e-11) a tolerance of
  // 1e-12 cannot meet.
  integrator_.rtol = integrator_.atol = 1e-10;
  auto ekf = make(*plant,
                  "augment: [d]\n"
                  "process_noise: {x: 1.0e-4, d: 1.0e-2}\n"
                  "measurement_noise: {x: 1.0e-3}\n",
                  MeasurementModel{{0}, {0.0}}, dt);
  ASSERT_EQ(ekf->variable_names(), (std::vector<std::string>{"x", "d"}));
  const auto truth = make_integrator(*plant, integrator_);
  std::vector<double> x{0.0};
  std::vector<double> d{0.0};
  const std::vector<double> p = plant->default_parameters();
  ekf->reset(x, 7);
  constexpr int kStep = 20;
  int last_outside = -1;  // the last step whose estimate is off by 1e-6 or more
  for (int k = 0; k < 200; ++k) {
    ekf->update(x);
    const double d_error = std::abs(ekf->estimate()[1] - d[0]);
    const double x_error = std::abs(ekf->estimate()[0] - x[0]);
    if (d_error >= 1e-6 || x_error >= 1e-6)
      last_outside = k;
    if (k + 1 == kStep)
      d[0] = 0.5;
    const std::vector<double> u{k < 100 ? 1.0 : -0.5};
    ekf->predict(k * dt, u);
    truth->advance(PlantInputs{u, d, p}, k * dt, dt, x);
  }
  // d_k acts over interval k; y_{k+1} is the first measurement to show it.
  EXPECT_GE(last_outside, kStep);
  EXPECT_LE(last_outside, kStep + 12);
}

TEST_F(EkfTest, UnobservableAugmentationIsRefusedNamingTheDirection) {
  const auto plant = first_order();
  // A load disturbance and an output bias on the only measurement cannot be told apart.
  const std::string yaml = "augment: [d]\noutput_disturbances: [x]\n";
  try {
    make(*plant, yaml, MeasurementModel{{0}, {0.01}}, 0.1);
    FAIL() << "not refused";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("ekf.yaml:1:1"));
    EXPECT_THAT(e.what(), HasSubstr("not observable from the measured x"));
    EXPECT_THAT(e.what(), HasSubstr("rank 2 of 3"));
    EXPECT_THAT(e.what(), HasSubstr(" x_bias]"));
    EXPECT_THAT(e.what(), HasSubstr(" d "));
  }
  auto warned = make(*plant, yaml + "observability: warn\n", MeasurementModel{{0}, {0.01}}, 0.1);
  const auto statistics = warned->statistics();
  ASSERT_TRUE(statistics.contains("warnings"));
  EXPECT_THAT(statistics["warnings"][0].get<std::string>(), HasSubstr("x_bias"));
}

TEST_F(EkfTest, SettingsAreRefusedWhereTheyAreWrong) {
  const auto plant = first_order();
  const MeasurementModel measured{{0}, {0.01}};
  const auto refusal = [&](const std::string& yaml) {
    try {
      make(*plant, yaml, measured, 0.1);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(
      refusal("augment: [d, Caf]\n"),
      HasSubstr("ekf.yaml:1:14: augment[1]: 'Caf' is neither a disturbance nor a parameter of the "
                "plant (disturbances: d; parameters: K, tau)"));
  EXPECT_THAT(refusal("output_disturbances: [y]\n"),
              HasSubstr("'y' is not a measured state (measured: x)"));
  EXPECT_THAT(refusal("process_noise: {x: -1}\n"), HasSubstr("ekf.yaml:1:20"));
  EXPECT_THAT(refusal("measurement_noise: {x: 0}\n"), HasSubstr("> 0"));
  EXPECT_THAT(refusal("initial_std: {q: 1}\n"), HasSubstr("'q' is not one of x"));
  EXPECT_THAT(refusal("observability: maybe\n"), HasSubstr("ekf.yaml:1:16"));
  EXPECT_THAT(refusal("gain: 1\n"), HasSubstr("gain"));
}

TEST_F(EkfTest, PassesTheEstimatorConformanceChecks) {
  const auto plant = first_order();
  const MeasurementModel measured{{0}, {0.05}};
  auto ekf = make(*plant, "augment: [d]\n", measured, 0.1);
  const auto run = conformance::simulated_estimator_run(*plant, measured, integrator_, 0.1, 40, 3);
  EXPECT_TRUE(conformance::same_seed_same_estimates(*ekf, run, 11));
  EXPECT_TRUE(conformance::clones_agree_across_threads(*ekf, run, 11));
  auto copy = clone_estimator(ekf);
  EXPECT_EQ(copy->variable_names(), (std::vector<std::string>{"x", "d"}));
}

}  // namespace
}  // namespace gs
