// The pid plugin configured from YAML: parameters, bounds, normalisation and refusals.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

class PidControllerTest : public ::testing::Test {
 protected:
  PidControllerTest() {
    plant_ = loader_.create_plant("cstr", PlantArgs{empty_});
    loop_.dt = 0.5;
    loop_.controlled_names = {"Cb", "V"};
    loop_.controlled_states = {1, 4};
  }
  PluginPtr<Controller> make(const std::string& yaml) {
    const ConfigNode settings = ConfigNode::parse(yaml, "pid.yaml");
    return loader_.create_controller("pid", ControllerArgs{settings, *plant_, loop_});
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

  ConfigNode empty_ = ConfigNode::parse("{}", "test");
  PluginLoader loader_;
  PluginPtr<Plant> plant_;
  ControlLoop loop_;
};

TEST_F(PidControllerTest, PhysicalParametersAreTheGains) {
  auto pid = make(R"(
loops:
  - {measured: Cb, input: Tc, kp: 3, tau_i: 0.5, tau_d: 0.1}
)");
  const ParameterSpace space = pid->parameter_space();
  ASSERT_EQ(space.size(), 3u);
  EXPECT_EQ(space.names[0], "Cb.kp");
  EXPECT_EQ(space.names[2], "Cb.tau_d");
  EXPECT_EQ(pid->parameters(), (std::vector<double>{3.0, 0.5, 0.1}));
  EXPECT_EQ(space.lower[0], -100.0);
  EXPECT_EQ(pid->signal_names(), (std::vector<std::string>{"kp_Cb", "tau_i_Cb", "tau_d_Cb"}));
}

TEST_F(PidControllerTest, NormalisedParametersMapOntoTheBounds) {
  auto pid = make(R"(
parameterisation: normalised
tau_i_offset: 1.0e-6
loops:
  - {measured: V, input: Fin, kp: 0.5, tau_i: 1.0, tau_d: 0.01,
     bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
)");
  EXPECT_EQ(pid->parameters(), (std::vector<double>{0.0, 0.0, -1.0}));
  EXPECT_EQ(pid->parameter_space().lower, (std::vector<double>{-1.0, -1.0, -1.0}));
  const std::vector<double> a{1.0, -1.0, 1.0};
  pid->set_parameters(a);
  const auto gains = pid->signals();
  EXPECT_DOUBLE_EQ(gains[0], 1.0);
  EXPECT_DOUBLE_EQ(gains[1], 0.0);
  EXPECT_DOUBLE_EQ(gains[2], 1.0);
}

TEST_F(PidControllerTest, SaveAndLoadRoundTrip) {
  auto pid = make("loops: [{measured: Cb, input: Tc, kp: 3, tau_i: 0.5, tau_d: 0.1}]");
  const nlohmann::json saved = pid->save();
  EXPECT_EQ(saved["parameters"]["Cb.kp"], 3.0);
  auto other = make("loops: [{measured: Cb, input: Tc, kp: 1, tau_i: 1, tau_d: 0}]");
  other->load(saved);
  EXPECT_EQ(other->parameters(), pid->parameters());
  nlohmann::json wrong = saved;
  wrong["parameters"]["Cb.kq"] = 1.0;
  EXPECT_THROW(other->load(wrong), ConfigError);
}

TEST_F(PidControllerTest, RefusesBadSettings) {
  EXPECT_THAT(error_of("loops: [{measured: Ca, input: Tc, kp: 1, tau_i: 1, tau_d: 0}]"),
              HasSubstr("'Ca' is not a controlled variable of the loop (loop.controlled: Cb, V)"));
  EXPECT_THAT(error_of("loops: [{measured: Cb, input: Tk, kp: 1, tau_i: 1, tau_d: 0}]"),
              HasSubstr("no input named 'Tk'"));
  EXPECT_THAT(error_of("loops: [{measured: Cb, input: Tc, kp: 1, tau_i: 1, tau_d: 0, kd: 2}]"),
              HasSubstr("unknown key 'kd'"));
  EXPECT_THAT(error_of("loops: [{measured: Cb, input: Tc, kp: 1, tau_i: 1}]"),
              HasSubstr("missing required key 'tau_d'"));
  EXPECT_THAT(error_of(R"(loops:
  - {measured: Cb, input: Tc, kp: 1, tau_i: 1, tau_d: 0}
  - {measured: V, input: Tc, kp: 1, tau_i: 1, tau_d: 0})"),
              HasSubstr("input 'Tc' is already manipulated by another loop"));
  EXPECT_THAT(error_of("loops: [{measured: Cb, input: Tc, kp: 1, tau_i: 1, tau_d: 0, "
                       "bounds: {kp: [5, -5]}}]"),
              HasSubstr("expected low < high, found [5, -5]"));
  EXPECT_THAT(error_of("loops: [{measured: Cb, input: Tc, kp: 30, tau_i: 1, tau_d: 0, "
                       "bounds: {kp: [-5, 25]}}]"),
              HasSubstr("30 is outside its bounds [-5, 25]"));
  EXPECT_THAT(error_of("loops: [{measured: Cb, input: Tc, kp: 1, tau_i: 1, tau_d: 0, "
                       "bounds: {tau_i: [0, 2]}}]"),
              HasSubstr("tau_i + tau_i_offset must stay positive"));
  EXPECT_THAT(error_of("parameterisation: normalised\n"
                       "loops: [{measured: Cb, input: Tc, kp: 1, tau_i: 1, tau_d: 0}]"),
              HasSubstr("normalised gains need bounds.kp"));
  EXPECT_THAT(error_of("form: pi\nloops: [{measured: Cb, input: Tc, kp: 1, tau_i: 1, tau_d: 0}]"),
              HasSubstr("expected one of velocity, position, found 'pi'"));
  EXPECT_THAT(error_of("derivative_sign: 2\n"
                       "loops: [{measured: Cb, input: Tc, kp: 1, tau_i: 1, tau_d: 0}]"),
              HasSubstr("expected 1 or -1, found '2'"));
  EXPECT_THAT(error_of("loops: []"), HasSubstr("expected at least one loop"));
}

TEST_F(PidControllerTest, ErrorsNameFileLineAndKey) {
  const std::string message = error_of("form: velocity\nloops:\n  - {measured: Cb, input: Tc, "
                                       "kp: fast, tau_i: 1, tau_d: 0}\n");
  EXPECT_THAT(message, HasSubstr("pid.yaml:3:"));
  EXPECT_THAT(message, HasSubstr("loops[0].kp: expected a number, found 'fast'"));
  EXPECT_THAT(message, HasSubstr("reported by controller plugin 'pid'"));
}

}  // namespace
}  // namespace gs
