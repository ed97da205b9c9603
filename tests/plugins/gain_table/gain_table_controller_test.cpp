// The gain_table plugin: interpolation at, between and outside the breakpoints, its parameters,
// and the settings it refuses.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/history.hpp"
#include "gainsched/observation.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

// Cb* breakpoints 0.2, 0.4, 0.8; the V loop's gains do not change with the schedule.
constexpr const char* kTable = R"(
schedule_on: {setpoint: Cb}
breakpoints: [0.2, 0.4, 0.8]
loops:
  - measured: Cb
    input: Tc
    bounds: {kp: [-5, 25], tau_i: [0.5, 20], tau_d: [0, 10]}
    table: {kp: [1, 3, 11], tau_i: [2, 4, 4], tau_d: [0, 0.5, 0.1]}
  - measured: V
    input: Fin
    bounds: {kp: [0, 1], tau_i: [0.5, 2], tau_d: [0, 1]}
    table: {kp: [0.5, 0.5, 0.5], tau_i: [1, 1, 1], tau_d: [0, 0, 0]}
)";

class GainTableTest : public ::testing::Test {
 protected:
  GainTableTest() : measurements_(1, 5), shown_(1, 2) {
    plant_ = loader_.create_plant("cstr", PlantArgs{empty_});
    loop_.dt = 0.5;
    loop_.controlled_names = {"Cb", "V"};
    loop_.controlled_states = {1, 4};
  }
  PluginPtr<Controller> make(const std::string& yaml) {
    const ConfigNode settings = ConfigNode::parse(yaml, "gain_table.yaml");
    return loader_.create_controller("gain_table", ControllerArgs{settings, *plant_, loop_});
  }
  std::string error_of(const std::string& yaml) {
    try {
      make(yaml);
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected a ConfigError for:\n" << yaml;
    return "";
  }
  // The gains the controller uses with Cb* = cb_setpoint and the measured T = temperature.
  std::vector<double> gains_at(Controller& controller, double cb_setpoint,
                               double temperature = 327.0) {
    const std::vector<double> state{0.8, 0.1, 0.0, temperature, 100.0};
    const std::vector<double> setpoint{cb_setpoint, 100.0};
    const std::vector<double> previous{302.0, 100.0};
    measurements_.fill(state);
    shown_.fill(setpoint);
    std::vector<double> inputs = previous;
    controller.reset();
    controller.compute(Observation(measurements_, shown_, setpoint, previous, 0, 0.0, 0.5), inputs);
    const auto signals = controller.signals();
    return {signals.begin(), signals.end()};
  }

  ConfigNode empty_ = ConfigNode::parse("{}", "test");
  PluginLoader loader_;
  PluginPtr<Plant> plant_;
  ControlLoop loop_;
  History measurements_;
  History shown_;
};

TEST_F(GainTableTest, InterpolatesBetweenBreakpointsAndHoldsOutside) {
  auto table = make(kTable);
  EXPECT_EQ(table->signal_names(), (std::vector<std::string>{"kp_Cb", "tau_i_Cb", "tau_d_Cb",
                                                             "kp_V", "tau_i_V", "tau_d_V"}));
  using G = std::vector<double>;
  const auto cb = [&](double sp) {
    const G all = gains_at(*table, sp);
    return G(all.begin(), all.begin() + 3);
  };
  // At the breakpoints: the table entries.
  EXPECT_EQ(cb(0.2), (G{1, 2, 0}));
  EXPECT_EQ(cb(0.4), (G{3, 4, 0.5}));
  EXPECT_EQ(cb(0.8), (G{11, 4, 0.1}));
  // Between: linear. 0.3 is halfway through [0.2, 0.4]; 0.7 three quarters through [0.4, 0.8].
  const G mid = cb(0.3);
  EXPECT_DOUBLE_EQ(mid[0], 2.0);
  EXPECT_DOUBLE_EQ(mid[1], 3.0);
  EXPECT_DOUBLE_EQ(mid[2], 0.25);
  const G three_quarters = cb(0.7);
  EXPECT_DOUBLE_EQ(three_quarters[0], 9.0);
  EXPECT_DOUBLE_EQ(three_quarters[1], 4.0);
  EXPECT_DOUBLE_EQ(three_quarters[2], 0.2);
  // Outside: the nearest end's entries.
  EXPECT_EQ(cb(0.05), (G{1, 2, 0}));
  EXPECT_EQ(cb(0.95), (G{11, 4, 0.1}));
  // The V loop's column is constant.
  const G all = gains_at(*table, 0.3);
  EXPECT_EQ(G(all.begin() + 3, all.end()), (G{0.5, 1, 0}));
}

TEST_F(GainTableTest, SchedulesOnAMeasurement) {
  auto table = make(R"(
schedule_on: {measurement: T}
breakpoints: [320, 340]
loops:
  - {measured: Cb, input: Tc, table: {kp: [2, 4], tau_i: [1, 3], tau_d: [0, 1]}}
)");
  EXPECT_EQ(gains_at(*table, 0.4, 310.0), (std::vector<double>{2, 1, 0}));
  EXPECT_EQ(gains_at(*table, 0.4, 335.0), (std::vector<double>{3.5, 2.5, 0.75}));
  EXPECT_EQ(gains_at(*table, 0.4, 350.0), (std::vector<double>{4, 3, 1}));
}

TEST_F(GainTableTest, OneBreakpointIsAFixedGainPid) {
  auto table = make(R"(
schedule_on: {setpoint: Cb}
breakpoints: [0.5]
loops:
  - {measured: Cb, input: Tc, table: {kp: [2], tau_i: [1], tau_d: [0.5]}}
)");
  EXPECT_EQ(gains_at(*table, 0.1), (std::vector<double>{2, 1, 0.5}));
  EXPECT_EQ(gains_at(*table, 0.9), (std::vector<double>{2, 1, 0.5}));
}

TEST_F(GainTableTest, TheTableEntriesAreTheParameters) {
  auto table = make(kTable);
  const ParameterSpace space = table->parameter_space();
  ASSERT_EQ(space.size(), 18u);
  EXPECT_EQ(space.names[0], "Cb.kp[0]");
  EXPECT_EQ(space.names[3], "Cb.tau_i[0]");
  EXPECT_EQ(space.names[17], "V.tau_d[2]");
  EXPECT_EQ(space.lower[0], -5.0);
  EXPECT_EQ(space.upper[3], 20.0);
  std::vector<double> parameters = table->parameters();
  EXPECT_EQ(std::vector<double>(parameters.begin(), parameters.begin() + 3),
            (std::vector<double>{1, 3, 11}));
  parameters[1] = 5.0;  // Cb.kp at 0.4
  table->set_parameters(parameters);
  EXPECT_DOUBLE_EQ(gains_at(*table, 0.3)[0], 3.0);
  EXPECT_THROW(table->set_parameters(std::vector<double>(17, 0.0)), ConfigError);

  // Normalised: the same table, each entry as a in [-1, 1] within the loop's bounds.
  auto normalised = make(std::string(kTable) + "parameterisation: normalised\n");
  EXPECT_EQ(normalised->parameter_space().lower[0], -1.0);
  EXPECT_DOUBLE_EQ(normalised->parameters()[0], -0.6);  // kp 1 in [-5, 25]
  const std::vector<double> from_normalised = gains_at(*normalised, 0.4);
  const std::vector<double> physical{3, 4, 0.5, 0.5, 1, 0};
  for (std::size_t i = 0; i < physical.size(); ++i) {
    EXPECT_NEAR(from_normalised[i], physical[i], 1e-14) << i;  // through a and back
  }
  std::vector<double> a = normalised->parameters();
  a[2] = 1.0;  // Cb.kp at 0.8 -> the top of [-5, 25]
  normalised->set_parameters(a);
  EXPECT_DOUBLE_EQ(gains_at(*normalised, 0.9)[0], 25.0);

  // Saved by name (the default format) and loaded back.
  auto other = make(kTable);
  other->load(table->save());
  EXPECT_EQ(other->parameters(), table->parameters());
}

TEST_F(GainTableTest, ComputeDoesNotAllocate) {
  auto table = make(kTable);
  const std::vector<double> state{0.8, 0.1, 0.0, 327.0, 100.0};
  const std::vector<double> setpoint{0.3, 100.0};
  const std::vector<double> previous{302.0, 100.0};
  measurements_.fill(state);
  shown_.fill(setpoint);
  const Observation observation(measurements_, shown_, setpoint, previous, 0, 0.0, 0.5);
  std::vector<double> inputs = previous;
  std::size_t allocations = 0;
  {
    testing::CountAllocations counter;
    for (int i = 0; i < 5; ++i)
      table->compute(observation, inputs);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
}

TEST_F(GainTableTest, RefusesBadSettings) {
  const std::string loop = R"(
loops:
  - {measured: Cb, input: Tc, table: {kp: [1, 2], tau_i: [1, 1], tau_d: [0, 0]}}
)";
  const std::string schedule = "schedule_on: {setpoint: Cb}\n";
  const std::string breakpoints = "breakpoints: [0.2, 0.4]\n";
  EXPECT_THAT(error_of(breakpoints + loop), HasSubstr("missing required key 'schedule_on'"));
  EXPECT_THAT(error_of(schedule + loop), HasSubstr("missing required key 'breakpoints'"));
  EXPECT_THAT(error_of("schedule_on: {setpoint: Cb, measurement: T}\n" + breakpoints + loop),
              HasSubstr("schedule_on: expected exactly one of {setpoint: <controlled variable>} "
                        "or {measurement: <state>}"));
  EXPECT_THAT(error_of("schedule_on: {}\n" + breakpoints + loop),
              HasSubstr("schedule_on: expected exactly one of"));
  EXPECT_THAT(error_of("schedule_on: {setpoint: T}\n" + breakpoints + loop),
              HasSubstr("schedule_on.setpoint: 'T' is not a controlled variable of the loop"));
  EXPECT_THAT(error_of("schedule_on: {measurement: Tk}\n" + breakpoints + loop),
              HasSubstr("schedule_on.measurement: "));
  EXPECT_THAT(error_of("schedule_on: {state: T}\n" + breakpoints + loop),
              HasSubstr("schedule_on.state: unknown key 'state'"));
  EXPECT_THAT(error_of(schedule + "breakpoints: []\n" + loop),
              HasSubstr("breakpoints: expected at least one breakpoint"));
  EXPECT_THAT(error_of(schedule + "breakpoints: [0.2, 0.4, 0.3]\n" + loop),
              HasSubstr("breakpoints[2]: breakpoints must increase strictly, found 0.3 after 0.4"));
  EXPECT_THAT(error_of(schedule + "breakpoints: [0.2, 0.4, 0.6]\n" + loop),
              HasSubstr("loops[0].table.kp: expected 3 values (one per breakpoint), found 2"));
  EXPECT_THAT(error_of(schedule + breakpoints +
                       "loops: [{measured: Cb, input: Tc, table: {kp: [1, 2], tau_i: [1, 1]}}]\n"),
              HasSubstr("loops[0].table: missing required key 'tau_d'"));
  EXPECT_THAT(error_of(schedule + breakpoints + "loops: [{measured: Cb, input: Tc}]\n"),
              HasSubstr("loops[0]: missing required key 'table'"));
  EXPECT_THAT(error_of(schedule + breakpoints +
                       "loops: [{measured: Cb, input: Tc, table: {kp: [1, 2], tau_i: [1, 1], "
                       "tau_d: [0, 0], kd: [0, 0]}}]\n"),
              HasSubstr("loops[0].table.kd: unknown key 'kd'"));
  EXPECT_THAT(error_of(schedule + breakpoints +
                       "loops: [{measured: Cb, input: Tc, bounds: {kp: [-5, 25]}, "
                       "table: {kp: [1, 30], tau_i: [1, 1], tau_d: [0, 0]}}]\n"),
              HasSubstr("loops[0].table.kp[1]: 30 is outside its bounds [-5, 25]"));
  EXPECT_THAT(error_of(schedule + breakpoints + "parameterisation: normalised\n" + loop),
              HasSubstr("loops[0]: normalised gains need bounds.kp for this loop"));
  EXPECT_THAT(error_of(schedule + breakpoints + "form: pi\n" + loop),
              HasSubstr("form: expected one of velocity, position, found 'pi'"));
  EXPECT_THAT(error_of(schedule + breakpoints + "loops: []\n"),
              HasSubstr("loops: expected at least one loop"));
  EXPECT_THAT(error_of(schedule + breakpoints + R"(
loops:
  - {measured: Cb, input: Tc, table: {kp: [1, 2], tau_i: [1, 1], tau_d: [0, 0]}}
  - {measured: V, input: Tc, table: {kp: [1, 2], tau_i: [1, 1], tau_d: [0, 0]}}
)"),
              HasSubstr("loops[1].input: input 'Tc' is already manipulated by another loop"));
}

}  // namespace
}  // namespace gs
