// Bad experiment files: each is refused with a message naming the file, line, key and what was
// expected. The valid base file is the paper preset plus a PID.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "experiment_error.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

constexpr const char* kPid = R"(
controllers:
  pid:
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
)";

using gs::testing::BadFile;
using gs::testing::error_of;

class ExperimentErrors : public ::testing::TestWithParam<BadFile> {};

TEST_P(ExperimentErrors, AreRefusedWithAClearMessage) {
  const std::string message = error_of(GetParam().yaml);
  for (const auto& part : GetParam().expected)
    EXPECT_THAT(message, HasSubstr(part));
}

const std::string paper = std::string("preset: paper\n") + kPid;

INSTANTIATE_TEST_SUITE_P(
    Cases, ExperimentErrors,
    ::testing::Values(
        BadFile{"empty file", "", {"bad.yaml", "the experiment file is empty"}},
        BadFile{"not a mapping", "- 1\n- 2\n", {"expected a mapping of experiment sections"}},
        BadFile{
            "syntax error", "plant: {plugin: cstr\nloop: 1\n", {"bad.yaml:", "YAML syntax error"}},
        BadFile{"unknown top-level key",
                paper + "scenaros: {}\n",
                {"bad.yaml:", "unknown key 'scenaros'; did you mean 'scenarios'?"}},
        BadFile{"unknown preset",
                std::string("preset: papr\n") + kPid,
                {"bad.yaml:1:9: preset: no preset named 'papr'; did you mean 'paper'?"}},
        BadFile{"missing plant",
                std::string("loop: {dt: 1, controlled: [x]}\n") + kPid,
                {"(top level): missing required key 'plant'"}},
        BadFile{"unknown plant plugin",
                std::string("plant: {plugin: cstrr}\n") + kPid,
                {"no plant plugin named 'cstrr'; did you mean 'cstr'?"}},
        BadFile{"unknown plant key",
                paper + "plant: {plugin: cstr, parameter: {}}\n",
                {"plant.parameter: unknown key 'parameter'; did you mean 'parameters'?"}},
        BadFile{
            "unknown plant parameter",
            paper + "plant: {parameters: {Tff: 300}}\n",
            {"bad.yaml:", "plant.parameters.Tff", "no parameter named 'Tff'; did you mean 'Tf'?"}},
        BadFile{"parameter of the wrong type",
                paper + "plant: {parameters: {Tf: hot}}\n",
                {"plant.parameters.Tf: expected a number, found 'hot'"}},
        BadFile{
            "initial state of the wrong length",
            paper + "plant: {initial_state: [1, 2]}\n",
            {"plant.initial_state: expected 5 values (one per state: Ca, Cb, Cc, T, V), found 2"}},
        BadFile{"NaN in the file",
                paper + "loop: {dt: .nan}\n",
                {"loop.dt: expected a finite number, found '.nan'"}},
        BadFile{"non-positive dt",
                paper + "loop: {dt: 0}\n",
                {"bad.yaml:", "loop.dt: expected a positive time step, found 0"}},
        BadFile{"dt of the wrong type",
                paper + "loop: {dt: [1]}\n",
                {"loop.dt: expected a number, found a sequence"}},
        BadFile{"unknown loop key",
                paper + "loop: {warm_up: {}}\n",
                {"loop.warm_up: unknown key 'warm_up'; did you mean 'warmup'?"}},
        BadFile{"controlled state that does not exist",
                paper + "loop: {controlled: [Cb, Vol]}\n",
                {"loop.controlled[1]: the plant has no state named 'Vol'"}},
        BadFile{"controlled state listed twice",
                paper + "loop: {controlled: [Cb, Cb]}\n",
                {"loop.controlled[1]: 'Cb' is listed twice"}},
        BadFile{"cost weight for an uncontrolled state",
                paper + "loop: {cost: {setpoint_error: {T: 1}}}\n",
                {"loop.cost.setpoint_error.T: unknown key 'T'"}},
        BadFile{"negative cost weight",
                paper + "loop: {cost: {input_change: {Tc: -1}}}\n",
                {"loop.cost.input_change.Tc: expected a non-negative number, found -1"}},
        BadFile{
            "noise distribution unknown",
            paper + "loop: {noise: {distribution: normal}}\n",
            {"loop.noise.distribution: expected one of none, uniform, gaussian, found 'normal'"}},
        BadFile{"negative noise scale",
                paper + "loop: {noise: {scale: {T: -0.1}}}\n",
                {"loop.noise.scale.T: expected a non-negative number"}},
        BadFile{
            "warm-up input outside its bounds",
            paper + "loop: {warmup: {inputs: {Tc: 500}}}\n",
            {"loop.warmup: the warm-up value of input 'Tc' is 500, outside its bounds [290, 450]"}},
        BadFile{"warm-up missing an input",
                std::string("plant: {plugin: cstr}\nloop: {dt: 1, controlled: [Cb], warmup: "
                            "{steps: 2, inputs: {Tc: 300}}}\nscenarios: {s: {steps: 5, "
                            "setpoints: {Cb: 0.5}}}\n") +
                    kPid,
                {"loop.warmup.inputs: missing the warm-up value of input 'Fin'"}},
        BadFile{"unknown integrator method",
                paper + "integrator: {method: rk45}\n",
                {"integrator.method: expected one of cvode_bdf, cvode_adams, arkode_erk, dopri5"}},
        BadFile{"non-positive tolerance",
                paper + "integrator: {rtol: -1e-8}\n",
                {"integrator.rtol", "positive"}},
        BadFile{"scenario setpoint missing",
                paper + "scenarios: {mine: {steps: 10, setpoints: {Cb: 0.5}}}\n",
                {"scenarios.mine.setpoints: missing the setpoint of controlled state 'V'"}},
        BadFile{"scenario setpoint for an unknown variable",
                paper + "scenarios: {mine: {steps: 10, setpoints: {Cb: 0.5, V: 100, T: 300}}}\n",
                {"scenarios.mine.setpoints.T: unknown key 'T'"}},
        BadFile{"schedule out of order",
                paper + "scenarios: {mine: {steps: 100, setpoints: {V: 100, Cb: {steps: [0, 50, "
                        "20], values: [0.1, 0.2, 0.3]}}}}\n",
                {"scenarios.mine.setpoints.Cb.steps[2]: steps must increase strictly"}},
        BadFile{"schedule beyond the horizon",
                paper + "scenarios: {mine: {steps: 30, setpoints: {V: 100, Cb: {blocks: [0.1, "
                        "0.2], block_steps: 40}}}}\n",
                {"scenarios.mine.setpoints.Cb.blocks: block 1 would start at step 40, beyond the "
                 "30 steps"}},
        BadFile{"zero steps",
                paper + "scenarios: {mine: {steps: 0, setpoints: {V: 1, Cb: 1}}}\n",
                {"scenarios.mine.steps: expected a positive number of steps, found 0"}},
        BadFile{"unknown disturbance",
                paper + "scenarios: {mine: {steps: 5, setpoints: {V: 1, Cb: 1}, disturbances: "
                        "{Cbf: 1}}}\n",
                {"scenarios.mine.disturbances.Cbf: the plant has no disturbance named 'Cbf'; did "
                 "you mean 'Caf'?"}},
        BadFile{"unknown sub-episode key",
                paper + "scenarios: {mine: {steps: 5, setpoints: {V: 1, Cb: 1}, sub_episodes: "
                        "[{setpoint: {}}]}}\n",
                {"scenarios.mine.sub_episodes[0].setpoint: unknown key 'setpoint'; did you mean "
                 "'setpoints'?"}},
        BadFile{"no controllers",
                std::string("preset: paper\ncontrollers: {}\n"),
                {"controllers: expected a mapping of named controllers"}},
        BadFile{"unknown controller plugin",
                std::string("preset: paper\ncontrollers: {c: {plugin: pdi}}\n"),
                {"no controller plugin named 'pdi'; did you mean 'pid'?"}},
        BadFile{"controller plugin of the wrong kind",
                std::string("preset: paper\ncontrollers: {c: {plugin: cstr}}\n"),
                {"'cstr' is a plant plugin", "not a controller plugin"}},
        BadFile{"duplicate key",
                paper + "controllers: {}\n",
                {"bad.yaml:", "controllers: key 'controllers' appears twice (first at line 3)"}},
        BadFile{"unknown controller key",
                std::string("preset: paper\ncontrollers: {pid: {plugin: pid, setings: {}}}\n"),
                {"controllers.pid.setings: unknown key 'setings'; did you mean 'settings'?"}},
        BadFile{
            "loop pairing names an unknown input",
            std::string(
                "preset: paper\ncontrollers: {c: {plugin: pid, settings: {loops: "
                "[{measured: Cb, input: Fout, kp: 1, tau_i: 1, tau_d: 0.1, bounds: {kp: [0, 2], "
                "tau_i: [0.1, 2], tau_d: [0.01, 1]}}]}}}\n"),
            {"controllers.c.settings.loops[0].input: the plant has no input named 'Fout'",
             "reported by controller plugin 'pid'"}},
        BadFile{"simulate names an unknown scenario",
                paper + "simulate: {scenario: tset}\n",
                {"simulate.scenario: no scenario named 'tset'; did you mean 'test'?"}},
        BadFile{"simulate names an unknown controller",
                paper + "simulate: {controller: pdi}\n",
                {"simulate.controller: no controller named 'pdi'; did you mean 'pid'?"}},
        BadFile{"run names an unknown test scenario",
                paper + "run: {test_scenarios: [tst]}\n",
                {"run.test_scenarios[0]: no scenario named 'tst'; did you mean 'test'?"}},
        BadFile{"unknown run key",
                paper + "run: {test_scenarios: [test], sedes: 3}\n",
                {"run.sedes: unknown key 'sedes'; did you mean 'seeds'?"}},
        BadFile{"simulate seed negative",
                paper + "simulate: {seed: -1}\n",
                {"simulate.seed: expected a non-negative integer, found '-1'"}}),
    [](const ::testing::TestParamInfo<BadFile>& param_info) {
      std::string name = param_info.param.what;
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c)))
          c = '_';
      }
      return name;
    });

TEST(Experiment, ThePaperPresetLoads) {
  const auto experiment = Experiment::parse(paper, "good.yaml");
  EXPECT_EQ(experiment->preset(), "paper");
  EXPECT_EQ(experiment->scenarios().size(), 6u);
  EXPECT_EQ(experiment->scenario("training").sub_episodes.size(), 3u);
  EXPECT_EQ(experiment->scenario("test").total_steps(), 119u);
  EXPECT_EQ(experiment->loop().warmup_inputs, (std::vector<double>{302.0, 99.0}));
  EXPECT_EQ(experiment->scenario("test_disturbance").sub_episodes[0].disturbances[0].at(71), 1.75);
  EXPECT_EQ(experiment->simulate_defaults().controller, "pid");
}

TEST(Experiment, UserValuesOverrideThePreset) {
  const auto experiment = Experiment::parse(
      paper + "loop: {dt: 0.5, noise: {enters_state: false}}\nplant: {parameters: {Tf: 360}}\n",
      "override.yaml");
  EXPECT_EQ(experiment->loop().dt, 0.5);
  EXPECT_FALSE(experiment->loop().noise.enters_state);
  EXPECT_EQ(experiment->loop().noise.scale[3], 0.1);  // still the preset's
  EXPECT_EQ(experiment->loop().parameters[experiment->plant().parameter_index("Tf")], 360.0);
}

}  // namespace
}  // namespace gs
