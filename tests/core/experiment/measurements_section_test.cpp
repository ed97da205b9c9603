// `loop.measurements` and the scenarios' and sub-episodes' overrides (loop_measurements.cpp):
// what a file declares ends up in LoopSettings::measurements and each sub-episode, every
// refusal has its exact message, and a controller reading an unmeasured state is refused.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "experiment_error.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using gs::testing::error_of;

// plants/cstr: states Ca, Cb, Cc, T, V; pid measures Cb and V.
std::string experiment(const std::string& measurements, const std::string& scenarios = "",
                       const std::string& controllers = "") {
  return std::string("plugin_paths: [\"") + GAINSCHED_PLUGIN_DIR + R"("]
plant: {plugin: cstr}
loop:
  dt: 0.5
  controlled: [Cb, V]
  measurements: )" +
         measurements + "\n" +
         (scenarios.empty() ? "scenarios: {step: {steps: 10, setpoints: {Cb: 0.2, V: 100}}}\n"
                            : scenarios) +
         "controllers:\n" +
         (controllers.empty() ? R"(  pid:
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 1, tau_i: 1, tau_d: 0}
        - {measured: V, input: Fin, kp: 1, tau_i: 1, tau_d: 0}
)"
                              : controllers);
}

TEST(MeasurementsSection, ReadsEachSensorInStateOrder) {
  const auto e = Experiment::parse(
      experiment("{V: {}, Cb: {std_dev: 0.01, delay: 2, period: 1.5}, T: {band: 0.5}}"), "m.yaml");
  const Measurements& m = e->loop().measurements;
  ASSERT_TRUE(m.declared);
  ASSERT_EQ(m.sensors.size(), 3u);
  EXPECT_EQ(m.sensors[0].name, "Cb");
  EXPECT_EQ(m.sensors[0].state, 1u);
  EXPECT_EQ(m.sensors[0].noise, NoiseDistribution::gaussian);
  EXPECT_EQ(m.sensors[0].scale, 0.01);
  EXPECT_EQ(m.sensors[0].delay, 2u);
  EXPECT_EQ(m.sensors[0].period, 3u);
  EXPECT_EQ(m.sensors[1].name, "T");
  EXPECT_EQ(m.sensors[1].noise, NoiseDistribution::uniform);
  EXPECT_EQ(m.sensors[1].scale, 0.5);
  EXPECT_EQ(m.sensors[2].name, "V");
  EXPECT_TRUE(m.sensors[2].ideal());
  EXPECT_FALSE(m.measures(0));
  EXPECT_TRUE(m.measures(4));
  EXPECT_TRUE(e->has_noise());
  const Measurements& sub = e->scenario("step").sub_episodes[0].measurements;
  ASSERT_EQ(sub.sensors.size(), 3u);
  EXPECT_EQ(sub.sensors[0].delay, 2u);
}

TEST(MeasurementsSection, WithoutASectionEveryStateIsMeasuredIdeally) {
  const auto e = Experiment::parse(experiment("null"), "m.yaml");
  EXPECT_FALSE(e->loop().measurements.declared);
  EXPECT_TRUE(e->loop().measurements.measures(0));
  EXPECT_FALSE(e->has_noise());
}

TEST(MeasurementsSection, ScenariosAndSubEpisodesWriteOverTheLoopsSensors) {
  const auto e = Experiment::parse(experiment("{Cb: {std_dev: 0.01}, V: {}, T: {}}", R"(scenarios:
  step:
    steps: 10
    setpoints: {Cb: 0.2, V: 100}
    measurements: {Cb: {delay: 3}, T: null}
    sub_episodes:
      - {}
      - {measurements: {Ca: {period: 1.0}}}
)"),
                                   "m.yaml");
  const Scenario& s = e->scenario("step");
  const Measurements& first = s.sub_episodes[0].measurements;
  ASSERT_EQ(first.sensors.size(), 2u);
  EXPECT_EQ(first.sensors[0].name, "Cb");
  EXPECT_EQ(first.sensors[0].scale, 0.01);  // the loop's noise, the scenario's delay
  EXPECT_EQ(first.sensors[0].delay, 3u);
  EXPECT_EQ(first.sensors[1].name, "V");
  const Measurements& second = s.sub_episodes[1].measurements;
  ASSERT_EQ(second.sensors.size(), 3u);
  EXPECT_EQ(second.sensors[0].name, "Ca");
  EXPECT_EQ(second.sensors[0].period, 2u);
}

TEST(MeasurementsSection, BadSensorsAreRefusedWithTheirLocation) {
  EXPECT_EQ(error_of(experiment("{Cbb: {}}")),
            "bad.yaml:6:23: loop.measurements.Cbb: the plant has no state named 'Cbb'; did you "
            "mean 'Cb'? (states: Ca, Cb, Cc, T, V)");
  EXPECT_EQ(error_of(experiment("{Cb: {std_dev: -0.1}, V: {}}")),
            "bad.yaml:6:32: loop.measurements.Cb.std_dev: expected a finite, non-negative number, "
            "found -0.1");
  EXPECT_EQ(error_of(experiment("{Cb: {band: .nan}, V: {}}")),
            "bad.yaml:6:29: loop.measurements.Cb.band: expected a finite number, found '.nan'");
  EXPECT_EQ(error_of(experiment("{Cb: {std_dev: 0.1, band: 0.1}, V: {}}")),
            "bad.yaml:6:43: loop.measurements.Cb.band: a sensor's noise is either gaussian "
            "(std_dev) or uniform (band), not both: remove one");
  EXPECT_EQ(error_of(experiment("{Cb: {period: 0.7}, V: {}}")),
            "bad.yaml:6:31: loop.measurements.Cb.period: a sampling period of 0.7 is not a "
            "multiple of the time step dt = 0.5");
  EXPECT_EQ(error_of(experiment("{Cb: {period: 0}, V: {}}")),
            "bad.yaml:6:31: loop.measurements.Cb.period: expected a positive sampling period, "
            "found 0");
  EXPECT_EQ(error_of(experiment("{Cb: {delay: -1}, V: {}}")).substr(0, 44),
            "bad.yaml:6:30: loop.measurements.Cb.delay: e");
  EXPECT_EQ(error_of(experiment("{Cb: {lag: 1}, V: {}}")).substr(0, 30),
            "bad.yaml:6:23: loop.measuremen");
  EXPECT_EQ(error_of(experiment("{Cb: 0.1, V: {}}")),
            "bad.yaml:6:22: loop.measurements.Cb: expected a sensor {std_dev or band, delay, "
            "period} ({} for an ideal one, null for none), found '0.1'");
  EXPECT_EQ(error_of(experiment("[Cb, V]")),
            "bad.yaml:6:17: loop.measurements: expected a mapping from plant states to sensors "
            "{std_dev or band, delay, period} (null: not measured), found a sequence");
}

TEST(MeasurementsSection, AControlledVariableThatIsNotMeasuredIsRefused) {
  EXPECT_EQ(error_of(experiment("{Cb: {}, T: {}}")),
            "bad.yaml:6:17: loop.measurements: controller 'pid' (pid) reads state 'V', which is "
            "not measured here (measured: Cb, T)");
}

TEST(MeasurementsSection, AnObservationOfAnUnmeasuredStateIsRefused) {
  const std::string mlp = R"(  net:
    plugin: mlp
    settings:
      observation:
        history: 1
        measurements: {Cb: [0, 1], T: [300, 400]}
        setpoints: {Cb: [0, 1]}
      network: {hidden: [4]}
      inputs: {Tc: [290, 310], Fin: [95, 105]}
)";
  EXPECT_EQ(error_of(experiment("{Cb: {}, V: {}}", "", mlp)),
            "bad.yaml:6:17: loop.measurements: controller 'net' (mlp) reads state 'T', which is "
            "not measured here (measured: Cb, V)");
  EXPECT_NO_THROW(Experiment::parse(experiment("{Cb: {}, T: {}}", "", mlp), "m.yaml"));
}

TEST(MeasurementsSection, AScenarioTakingAwayAReadStateIsRefusedThere) {
  EXPECT_EQ(error_of(experiment("{Cb: {}, V: {}}", R"(scenarios:
  step:
    steps: 10
    setpoints: {Cb: 0.2, V: 100}
    sub_episodes:
      - {}
      - {measurements: {V: null}}
)")),
            "bad.yaml:13:24: scenarios.step.sub_episodes[1].measurements: controller 'pid' (pid) "
            "reads state 'V', which is not measured here (measured: Cb)");
}

TEST(MeasurementsSection, AControllerPlanningFromTheWholeStateNeedsEveryStateMeasured) {
  EXPECT_EQ(error_of(experiment("{Cb: {}, V: {}, T: {}}", "",
                                "  mpc: {plugin: nmpc, settings: {horizon: 5}}\n")),
            "bad.yaml:6:17: loop.measurements: controller 'mpc' (nmpc) reads every state, and "
            "state 'Ca' is not measured here (measured: Cb, T, V): a controller that plans from "
            "the whole state needs every state measured, or an estimator that estimates the "
            "others from the measured ones (controllers.mpc.estimator, e.g. {plugin: ekf})");
  EXPECT_NO_THROW(Experiment::parse(experiment("{Ca: {}, Cb: {}, Cc: {}, T: {}, V: {}}", "",
                                               "  mpc: {plugin: nmpc, settings: {horizon: 5}}\n"),
                                    "m.yaml"));
  // open_loop reads nothing.
  EXPECT_NO_THROW(Experiment::parse(
      experiment("{T: {}}", "",
                 "  hold: {plugin: open_loop, settings: {inputs: {Tc: [300], Fin: [100]}}}\n"),
      "m.yaml"));
}

TEST(MeasurementsSection, AnEstimatorWithoutSettingsIsRefusedAtItsEntryOnce) {
  // Cc is unobservable from Cb, T and V, which the ekf's default (observability: refuse) refuses,
  // at the entry's place and the settings' path, as of a `settings: {}` written there.
  EXPECT_EQ(error_of(experiment("{Cb: {}, T: {}, V: {}}", "",
                                "  mpc:\n    plugin: nmpc\n    settings: {horizon: 5}\n"
                                "    estimator: {plugin: ekf}\n")),
            "bad.yaml:12:16: controllers.mpc.estimator.settings: ekf: the estimated variables are "
            "not observable from the measured Cb, T, V at the initial operating point "
            "(observability matrix of rank 4 of 5); unobservable direction(s), in units of each "
            "variable's size there: [1 Cc] (measure more, estimate less, or set observability: "
            "warn) (reported by estimator plugin 'ekf')");
}

}  // namespace
}  // namespace gs
