// Tuning rules against their formulas, worked by hand for K = 2, tau = 1.5, theta = tau_c = 0.35
// (and an integrator of rate 0.5), in the ideal form of the PID layer.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gainsched/engine/design/tuning_rules.hpp"
#include "gainsched/error.hpp"

namespace gs::design {
namespace {

using ::testing::HasSubstr;

void expect_gains(const PidGains& g, double kp, double tau_i, double tau_d) {
  EXPECT_NEAR(g.kp, kp, 1e-12);
  EXPECT_NEAR(g.tau_i, tau_i, 1e-12);
  EXPECT_NEAR(g.tau_d, tau_d, 1e-12);
}

const ProcessModel kFoptd{ResponseKind::self_regulating, 2.0, 1.5, 0.35, 0.0};
const ProcessModel kIntegrating{ResponseKind::integrating, 0.5, 0.0, 0.35, 0.0};

TEST(TuningRules, SimcPi) {
  // kp = 1.5 / (2 * 0.7), tau_i = min(1.5, 2.8).
  expect_gains(tune(kFoptd, 0.35, TuningRule::simc_pi, std::nullopt), 1.0714285714285714, 1.5, 0.0);
}

TEST(TuningRules, SimcPidIsTheSeriesImprovedSimcInIdealForm) {
  // Kc = (1.5 + 0.35/3) / 1.4, tau_I = 1.61667, tau_D = 0.11667; f = 1 + tau_D / tau_I.
  expect_gains(tune(kFoptd, 0.35, TuningRule::simc_pid, std::nullopt), 1.2380952380952381,
               1.7333333333333334, 0.10881410256410255);
}

TEST(TuningRules, ImcLambdaAndImcPid) {
  expect_gains(tune(kFoptd, 0.35, TuningRule::imc_pi, 0.35), 1.0714285714285714, 1.5, 0.0);
  // (2 tau + theta) / (K (2 lambda + theta)), tau + theta/2, tau theta / (2 tau + theta).
  expect_gains(tune(kFoptd, 0.35, TuningRule::imc_pid, 0.35), 1.5952380952380956, 1.675,
               0.15671641791044774);
}

TEST(TuningRules, IntegratingModels) {
  expect_gains(tune(kIntegrating, 0.35, TuningRule::simc_pi, std::nullopt), 2.857142857142857, 2.8,
               0.0);
  expect_gains(tune(kIntegrating, 0.35, TuningRule::imc_pi, std::nullopt), 4.285714285714286,
               1.0499999999999998, 0.0);
}

TEST(TuningRules, TheProportionalGainFollowsTheSignOfTheProcessGain) {
  ProcessModel negative = kFoptd;
  negative.gain = -2.0;
  EXPECT_NEAR(tune(negative, 0.35, TuningRule::simc_pi, std::nullopt).kp, -1.0714285714285714,
              1e-12);
}

TEST(TuningRules, RefusesWhatNoRuleCanTune) {
  try {
    tune(ProcessModel{ResponseKind::self_regulating, 1.0, 1.0, 0.0, 0.0}, 0.0, TuningRule::simc_pi,
         std::nullopt);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("tau_c + theta must be positive"));
  }
  EXPECT_THROW(tune(ProcessModel{}, 0.35, TuningRule::simc_pi, std::nullopt), ConfigError);
  try {
    parse_tuning_rule("ziegler");
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "unknown tuning rule 'ziegler': expected simc-pi, simc-pid, imc-pi or imc-pid");
  }
}

}  // namespace
}  // namespace gs::design
