// ekf predicts with the nominal model (plant.parameters) while the loop simulates a scenario's own
// plant (`parameters:`): on a mismatched plant its estimate differs from the one on the matched
// plant, and given the true values in its settings it is, bit for bit, the filter of an
// experiment whose plant.parameters are those values. Its statistics say which model it used.

#include <gtest/gtest.h>

#include <string>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

// A PID behind an ekf on the first-order plant with a noisy sensor of x; `ekf_settings` are the
// filter's extra settings (YAML map entries).
std::string experiment_text(const std::string& plant_parameters, const std::string& ekf_settings) {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: first_order, parameters: )" +
         plant_parameters + R"(}
integrator: {method: dopri5, rtol: 1.0e-10, atol: 1.0e-10}
loop: {dt: 0.1, controlled: [x], cost: {setpoint_error: {x: 1.0}},
       measurements: {x: {std_dev: 0.05}}}
scenarios:
  matched: {steps: 12, setpoints: {x: 1}}
  slow: {steps: 12, setpoints: {x: 1}, parameters: {tau: 0.8, K: 1.5}}
controllers:
  filtered:
    plugin: pid
    settings: {loops: [{measured: x, input: u, kp: 0.7, tau_i: 0.5, tau_d: 0}]}
    estimator: {plugin: ekf, settings: {process_noise: {x: 0.01})" +
         ekf_settings + R"(}}
)";
}

struct Rollout {
  Trajectory record;
  nlohmann::json statistics;
};

Rollout roll_out(const std::string& plant_parameters, const std::string& ekf_settings,
                 const std::string& scenario) {
  const auto e = Experiment::parse(experiment_text(plant_parameters, ekf_settings), "ekf.yaml");
  ClosedLoop loop(e->plant(), e->loop(), e->integrator(), e->create_controller("filtered"));
  loop.set_estimator(e->create_estimator("filtered"), e->estimator_measurements());
  const Scenario& s = e->scenario(scenario);
  Rollout out{Trajectory(loop.trajectory_columns(s)), {}};
  loop.run(s, 3, true, &out.record);
  out.statistics = loop.estimator()->statistics();
  return out;
}

TEST(EkfNominalModel, PredictsWithTheNominalModelOnTheScenariosPlant) {
  const Rollout matched = roll_out("{K: 1.0, tau: 0.5}", "", "matched");
  const Rollout mismatched = roll_out("{K: 1.0, tau: 0.5}", "", "slow");
  const Rollout told = roll_out("{K: 1.0, tau: 0.5}", ", parameters: {tau: 0.8, K: 1.5}", "slow");
  const Rollout reference = roll_out("{K: 1.5, tau: 0.8}", "", "matched");
  const std::size_t x_hat = matched.record.column("x_hat");
  EXPECT_NE(mismatched.record.at(5, x_hat), matched.record.at(5, x_hat));
  EXPECT_NE(mismatched.record.at(5, x_hat), told.record.at(5, x_hat));
  // The same model, the same plant and the same sensor noise: the same rollout, bit for bit, in
  // every column of the reference (the x_hat column included; `told` adds the param_ columns of
  // its scenario's plant).
  ASSERT_EQ(told.record.rows(), reference.record.rows());
  for (const std::string& name : reference.record.columns()) {
    for (std::size_t row = 0; row < reference.record.rows(); ++row) {
      ASSERT_EQ(told.record.at(row, told.record.column(name)),
                reference.record.at(row, reference.record.column(name)))
          << name << " row " << row;
    }
  }
  EXPECT_EQ(mismatched.statistics["model"], "nominal");
  EXPECT_EQ(told.statistics["model"], "parameters: tau, K");
  EXPECT_EQ(reference.statistics["model"], "nominal");
}

std::string refusal(const std::string& ekf_settings) {
  try {
    roll_out("{K: 1.0, tau: 0.5}", ekf_settings, "matched");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no refusal";
}

TEST(EkfNominalModel, RefusesAnUnknownNameANonFiniteValueAndNoMapping) {
  EXPECT_EQ(refusal(", parameters: {kk: 1.0}"),
            "ekf.yaml:13:84: controllers.filtered.estimator.settings.parameters.kk: 'kk' is not "
            "one of the plant's parameters (did you mean 'K'?) (K, tau) (reported by estimator "
            "plugin 'ekf')");
  EXPECT_EQ(refusal(", parameters: {K: .nan}"),
            "ekf.yaml:13:83: controllers.filtered.estimator.settings.parameters.K: expected a "
            "finite number, found '.nan' (reported by estimator plugin 'ekf')");
  EXPECT_EQ(refusal(", parameters: [K]"),
            "ekf.yaml:13:79: controllers.filtered.estimator.settings.parameters: expected a map "
            "of parameter values by name (K, tau), found a sequence (reported by estimator "
            "plugin 'ekf')");
}

// plants/cstr declares UA (jacket heat transfer coefficient x area) in [0, inf).
TEST(EkfNominalModel, RefusesAValueOutsideTheDeclaredRange) {
  const std::string text =
      "preset: paper\ncontrollers:\n  pid:\n    plugin: pid\n    settings: {loops: "
      "[{measured: Cb, input: Tc, kp: 3, tau_i: 0.03, tau_d: 0.8, bounds: {kp: [-5, 25], "
      "tau_i: [0, 20], tau_d: [0.01, 10]}}]}\n    estimator: {plugin: "
      "ekf, settings: {parameters: {UA: -1}}}\n";
  std::string message = "no refusal";
  try {
    const auto e = Experiment::parse(text, "ua.yaml");
    e->create_estimator("pid");
  } catch (const ConfigError& error) {
    message = error.what();
  }
  EXPECT_EQ(message,
            "ua.yaml:6:58: controllers.pid.estimator.settings.parameters.UA: parameter 'UA' = -1 "
            "is outside its range [0, inf] declared by the plant (reported by estimator plugin "
            "'ekf')");
}

}  // namespace
}  // namespace gs
