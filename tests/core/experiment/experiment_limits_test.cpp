// Experiment files that would attack or exhaust a run: names that would escape or corrupt an
// output folder, duplicates, sizes beyond the documented limits (limits.hpp), and values that
// make no sense. Each is refused at load time (what `validate` does) with the file, line, key and
// the limit or rule in the message.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "base_experiment.hpp"
#include "experiment_error.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs {
namespace {

using testing::base_with;
using ::testing::HasSubstr;

using gs::testing::BadFile;
using gs::testing::error_of;

class RefusedAtLoad : public ::testing::TestWithParam<BadFile> {};

TEST_P(RefusedAtLoad, WithTheRuleInTheMessage) {
  const std::string message = error_of(GetParam().yaml);
  for (const auto& part : GetParam().expected)
    EXPECT_THAT(message, HasSubstr(part));
}

TEST(RefusedAtLoad, TheBaseIsValid) {
  const auto experiment = Experiment::parse(testing::kBaseExperiment, "base.yaml");
  EXPECT_EQ(experiment->scenarios().size(), 2u);
  EXPECT_TRUE(experiment->warnings().empty());
}

INSTANTIATE_TEST_SUITE_P(
    Names, RefusedAtLoad,
    ::testing::Values(
        BadFile{"a controller name that climbs out",
                base_with("  p1:", "  ../../tmp/x/PWNED:"),
                {"bad.yaml:24:5: controllers.../../tmp/x/PWNED: the controller name "
                 "'../../tmp/x/PWNED' starts with '.'"}},
        BadFile{"a controller name with a slash",
                base_with("  p1:", "  a/b:"),
                {"bad.yaml:24:5:", "the controller name 'a/b' contains '/'"}},
        BadFile{"a scenario name with a backslash",
                base_with("  s2:", "  \"a\\\\b\":"),
                {"bad.yaml:", "the scenario name 'a\\b' contains '\\'"}},
        BadFile{"a scenario name with '..' inside",
                base_with("  s2:", "  a..b:"),
                {"the scenario name 'a..b' contains '..'"}},
        BadFile{"a scenario name starting with '-'",
                base_with("  s2:", "  -x:"),
                {"the scenario name '-x' starts with '-'"}},
        BadFile{"an empty scenario name",
                base_with("  s2:", "  \"\":"),
                {"the scenario name '' is empty"}},
        BadFile{"a control character",
                base_with("  s2:", "  \"a\\tb\":"),
                {"the scenario name 'a\\x09b' contains the control character U+0009"}},
        BadFile{"a quote (it would end a gnuplot string)",
                base_with("  s2:", "  'a\"b':"),
                {"the scenario name 'a\"b' contains '\"'"}},
        BadFile{"a name that is not UTF-8 (case 18)",
                base_with("name: base", "name: b\xe4se"),
                {"bad.yaml:1:7: name: the experiment name 'b\\xe4se' is not valid UTF-8 "
                 "(byte 0xe4 at offset 1)"}},
        BadFile{"an overlong UTF-8 form",
                base_with("name: base", "name: a\xc0\xaf"),
                {"is not valid UTF-8 (byte 0xc0 at offset 1)"}},
        BadFile{"a name above the length limit",
                base_with("name: base", "name: " + std::string(101, 'n')),
                {"is 101 bytes long, more than the limit of 100 (limits::identifier_bytes)"}},
        BadFile{"a budget name with a slash",
                base_with("      evaluations: 100",
                          "      evaluations: 100\n      budgets: {x/y: {evaluations: 10}}"),
                {"the budget name 'x/y' contains '/'"}}));

INSTANTIATE_TEST_SUITE_P(
    Duplicates, RefusedAtLoad,
    ::testing::Values(
        BadFile{"run.controllers (case 12)",
                base_with("  test_scenarios:", "  controllers: [p1, p1]\n  test_scenarios:"),
                {"bad.yaml:35:21: run.controllers[1]: 'p1' is listed twice (first as element 0)"}},
        BadFile{"run.test_scenarios (case 12)",
                base_with("[s1, s2]\n  seeds", "[s1, s1]\n  seeds"),
                {"run.test_scenarios[1]: 's1' is listed twice (first as element 0)"}},
        BadFile{"training.scenarios (case 12)",
                base_with("scenarios: [s1]", "scenarios: [s1, s1]"),
                {"training.scenarios[1]: 's1' is listed twice"}}));

INSTANTIATE_TEST_SUITE_P(
    Limits, RefusedAtLoad,
    ::testing::Values(
        BadFile{"1e8 steps (case 15)",
                base_with("    steps: 50", "    steps: 100000000"),
                {"bad.yaml:17:12: scenarios.s1.steps: 100000000 steps is more than the limit of "
                 "1000000 per scenario (limits::episode_steps)"}},
        BadFile{"2^63-1 steps (case 15)",
                base_with("    steps: 50", "    steps: 9223372036854775807"),
                {"9223372036854775807 steps is more than the limit of 1000000"}},
        BadFile{"sub-episodes adding up beyond the limit",
                base_with("    steps: 30\n",
                          "    steps: 30\n    sub_episodes: [{steps: 600000}, {steps: 600000}]\n"),
                {"scenarios.s2.sub_episodes[1]", "add up to more than the limit of 1000000 steps"}},
        BadFile{"a run with 1e12 seeds (case 14)",
                base_with("seeds: 2", "seeds: 1000000000000"),
                {"run.seeds: 1000000000000 seeds is more than the limit of 10000 (limits::seeds)"}},
        BadFile{"a run with 1e12 reps (case 14)",
                base_with("reps: 3", "reps: 1000000000000"),
                {"run.reps: 1000000000000 reps is more than the limit of 10000 (limits::reps)"}},
        BadFile{
            "seeds x reps over the rollout limit",
            base_with("seeds: 2\n  reps: 3", "seeds: 10000\n  reps: 10000"),
            {"run: 1 controller(s) x 10000 seed(s) x 2 test scenario(s) x 10000 rep(s) = "
             "200000000 test rollouts, more than the limit of 100000000 (limits::study_rollouts)"}},
        BadFile{"a warm-up beyond the history limit",
                base_with("  dt: 0.1", "  dt: 0.1\n  warmup: {steps: 100001, inputs: {u: 0}}"),
                {"loop.warmup.steps: a warm-up of 100001 steps is more than the limit of 100000 "
                 "(limits::history_steps)"}},
        BadFile{"a setpoint lag beyond the history limit",
                base_with("  dt: 0.1", "  dt: 0.1\n  setpoint_lag: 1000000"),
                {"loop.setpoint_lag: a lag of 1000000 steps is more than the limit of 100000"}},
        BadFile{"pso particles of 1e9 (case 27)",
                base_with("optimizer: random_search\n      settings: {batch_size: 10}",
                          "optimizer: pso\n      settings: {particles: 1000000000}"),
                {"settings.particles: 1000000000 is more than the limit of 100000 "
                 "(limits::optimizer_population)"}},
        BadFile{"de popsize of 1e9 (case 27)",
                base_with("optimizer: random_search\n      settings: {batch_size: 10}",
                          "optimizer: de\n      settings: {popsize: 1000000000, maxiter: 2}"),
                {"settings.popsize: 1000000000 is more than the limit of 100000 "
                 "(limits::optimizer_population)"}},
        BadFile{"a random_search batch of 1e9",
                base_with("batch_size: 10", "batch_size: 1000000000"),
                {"settings.batch_size: 1000000000 is more than the limit of 100000"}},
        BadFile{
            "a sweep of 1e8 points (case 27)",
            base_with("run:", "analysis:\n  steady_state: {sweep: {u: [-1, 1, 100000000]}}\nrun:"),
            {"analysis.steady_state.sweep.u[2]: 100000000 is more than the limit of 1000000 "
             "(limits::sweep_points)"}},
        BadFile{
            "1e5 episodes per evaluation",
            base_with("      evaluations: 100", "      evaluations: 100\n      episodes: 100000"),
            {"100000 episodes per evaluation is more than the limit of 10000"}}));

INSTANTIATE_TEST_SUITE_P(
    Values, RefusedAtLoad,
    ::testing::Values(
        BadFile{"a negative failure_cost (case 21)",
                base_with("      evaluations: 100",
                          "      evaluations: 100\n      failure_cost: -1.0e9"),
                {"training.failure_cost: expected a non-negative cost (a failed evaluation must "
                 "not beat one that succeeds), found -1000000000"}},
        BadFile{"dt of 1e-320 (case 31)",
                base_with("dt: 0.1", "dt: 1.0e-320"),
                {"bad.yaml:7:7: loop.dt: a time step of",
                 "is below the limit of 1e-12 "
                 "(limits::min_time_step)"}},
        BadFile{"rtol of 1e308 (case 31)",
                base_with("rtol: 1.0e-8", "rtol: 1.0e308"),
                {"integrator.rtol: expected a relative tolerance below 1, found 1e+308"}},
        BadFile{"rtol of 1e-300 (case 26)",
                base_with("rtol: 1.0e-8", "rtol: 1.0e-300"),
                {"integrator.rtol: expected a relative tolerance of at least 1e-14 (a few times "
                 "the double precision 2.22e-16), found 1e-300"}},
        BadFile{"tau = 0 (case 31): dx/dt is not finite",
                base_with("tau: 0.5}", "tau: 0.0}\n  initial_state: {x: 0.5}"),
                {"plant.initial_state: dx/dt of state 'x' is",
                 "at the initial state under the "
                 "initial inputs: check plant.parameters and plant.initial_state"}},
        BadFile{"a second YAML document (case 31)",
                testing::kBaseExperiment + "---\nname: other\n",  // line 38: the marker
                {"bad.yaml:38:1: (top level): a second YAML document starts here"}}));

TEST(RefusedAtLoad, ANegativeTimeConstantIsAnUnstableLagAndAccepted) {
  // tau < 0 is x' = (K u - x) / tau with a pole in the right half-plane: physics, not a typo.
  EXPECT_NO_THROW(Experiment::parse(base_with("tau: 0.5}", "tau: -0.5}"), "unstable.yaml"));
}

TEST(InitialState, OutsideTheDeclaredRangeIsRefusedWhereItIsWritten) {
  // cstr declares V in [0, inf): a negative volume is not a state of the reactor.
  const std::string message = error_of(
      "preset: paper\nplant: {initial_state: {V: -1}}\n"
      "controllers:\n  pid:\n    plugin: pid\n    settings:\n      loops:\n"
      "        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,\n"
      "           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}\n");
  EXPECT_THAT(message, HasSubstr("bad.yaml:2:24: plant.initial_state: the initial value of state "
                                 "'V' is -1, outside its range"));
  EXPECT_THAT(message, HasSubstr("declared by plant 'cstr'"));
}

TEST(InitialState, OfAScenarioOutsideTheRangeIsRefused) {
  const std::string message = error_of(
      "preset: paper\nscenarios:\n  low: {steps: 5, initial_state: {Ca: -10}, setpoints: {Cb: 0.1, "
      "V: 100}}\n"
      "controllers:\n  pid:\n    plugin: pid\n    settings:\n      loops:\n"
      "        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,\n"
      "           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}\n");
  EXPECT_THAT(message, HasSubstr("scenarios.low.initial_state: the initial value of state 'Ca' is "
                                 "-10, outside its range"));
}

TEST(InitialState, NotASteadyStateIsAWarningThatSaysByHowMuch) {
  // x' = (K u - x) / tau = (0 - 2) / 0.5 = -4 at x = 2, u = 0: 2 per unit of time relative to x,
  // 0.2 per step of dt = 0.1.
  const auto experiment = Experiment::parse(
      base_with("tau: 0.5}", "tau: 0.5}\n  initial_state: {x: 2.0}"), "drifting.yaml");
  ASSERT_EQ(experiment->warnings().size(), 1u);
  EXPECT_EQ(experiment->warnings()[0],
            "drifting.yaml:5:18: the initial state is not a steady state under the initial "
            "inputs: state 'x' moves at |dx/dt| = 4 (2 of its value per unit of time, 0.2 per "
            "step of dt = 0.1)");
}

TEST(InitialState, ASteadyStateGivesNoWarning) {
  // x = K u: 1.5 = 1 * 1.5.
  const std::string steady =
      testing::replaced(base_with("tau: 0.5}", "tau: 0.5}\n  initial_state: {x: 1.5}"), "  dt: 0.1",
                        "  dt: 0.1\n  initial_inputs: {u: 1.5}");
  EXPECT_TRUE(Experiment::parse(steady, "steady.yaml")->warnings().empty());
  const std::string input_only = base_with("  dt: 0.1", "  dt: 0.1\n  initial_inputs: {u: 1.5}");
  EXPECT_EQ(Experiment::parse(input_only, "drifting.yaml")->warnings().size(), 1u);
}

#ifdef GAINSCHED_TEST_PLUGIN_DIR
std::string named_plant(const std::string& state) {
  std::string yaml =
      base_with("  plugin: first_order\n  parameters: {K: 1.0, tau: 0.5}",
                "  plugin: named_by_settings\n  settings: {state: \"" + state + "\"}");
  yaml = std::string("plugin_paths: [\"") + GAINSCHED_TEST_PLUGIN_DIR + "\"]\n" + yaml;
  for (const std::string from :
       {"controlled: [x]", "{x: 1.0}", "{x: 0.01}", "{x: {blocks", "{x: 0.5}", "measured: x"}) {
    const auto at = yaml.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    const auto x = yaml.find('x', at + (from.front() == '{' ? 0 : from.find('x')));
    yaml.replace(x, 1, "\"" + state + "\"");
  }
  return yaml;
}

TEST(PlantNames, ThatAreBuiltInColumnsAreRefusedNamingThePlugin) {
  EXPECT_THAT(error_of(named_plant("time")),
              HasSubstr("plant plugin 'named_by_settings' declares a state 'time', which is the "
                        "name of a column gainsched writes itself (sub_episode, step, time, cost, "
                        "seed, converged, residual, t_start, t_end)"));
}

TEST(PlantNames, ThatCollideWithAnotherColumnAreRefused) {
  // A state "u" is the name of the plant's input: trajectory.csv would have two columns "u".
  EXPECT_THAT(error_of(named_plant("u")),
              HasSubstr("the trajectory columns of plant 'named_by_settings' with controller "
                        "plugin 'pid' name column 5 and column 6 'u'"));
}

TEST(PlantNames, WithACommaAreAcceptedAndQuotedInCsv) {
  const auto experiment = Experiment::parse(named_plant("a,b"), "comma.yaml");
  EXPECT_EQ(experiment->plant().states()[0].name, "a,b");
}
#endif

}  // namespace
}  // namespace gs
