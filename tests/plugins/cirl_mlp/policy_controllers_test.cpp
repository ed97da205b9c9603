// The cirl and mlp plugins configured from YAML: what they compute, their parameters, save/load,
// policy files, no allocation in compute(), and the settings they refuse.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "allocation_counter.hpp"
#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/history.hpp"
#include "gainsched/observation.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

const std::string kPolicies = std::string(GAINSCHED_SOURCE_DIR) + "/examples/cstr_paper/policies/";

constexpr const char* kObservation =
    "observation: {history: 3, measurements: {Cb: [0, 1], T: [350, 390], V: [90, 102]},\n"
    "              setpoints: {Cb: [0, 1], V: [99, 101]}}\n";

// An affine network (no hidden layer) with midpoint-friendly bounds: with every parameter 0
// the actions are 0 and each gain sits in the middle of its bounds.
const std::string kCirl = std::string(kObservation) + R"(
network: {hidden: []}
loops:
  - {measured: Cb, input: Tc, bounds: {kp: [-5, 25], tau_i: [1, 19], tau_d: [0, 1]}}
  - {measured: V, input: Fin, bounds: {kp: [0, 1], tau_i: [0.5, 1.5], tau_d: [0, 0.2]}}
)";

const std::string kPaperCirl = std::string(kObservation) + R"(
network: {hidden: [16, 16], activation: relu, output_activation: tanh}
derivative_sign: -1
tau_i_offset: 1.0e-6
loops:
  - {measured: Cb, input: Tc, bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
  - {measured: V, input: Fin, bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
)";

const std::string kMlp = std::string(kObservation) + R"(
network: {hidden: []}
inputs: {Tc: [290, 400], Fin: [99, 105]}
)";

// One step's observation of the CSTR at x0 = [0.8, 0, 0, 327, 102] with Cb* = 0.4, V* = 100.
struct ObservationAtX0 {
  ObservationAtX0() : measurements(3, 5), shown(3, 2) {
    measurements.fill(state);
    shown.fill(setpoint);
  }
  Observation observation() const {
    return Observation(measurements, shown, setpoint, previous, 0, 0.0, 0.5);
  }
  std::vector<double> state{0.8, 0.0, 0.0, 327.0, 102.0};
  std::vector<double> setpoint{0.4, 100.0};
  std::vector<double> previous{302.0, 99.0};
  History measurements;
  History shown;
};

class PolicyControllersTest : public ::testing::Test {
 protected:
  PolicyControllersTest() {
    plant_ = loader_.create_plant("cstr", PlantArgs{empty_});
    loop_.dt = 0.5;
    loop_.controlled_names = {"Cb", "V"};
    loop_.controlled_states = {1, 4};
  }
  PluginPtr<Controller> make(const std::string& plugin, const std::string& yaml) {
    const ConfigNode settings = ConfigNode::parse(yaml, plugin + ".yaml");
    return loader_.create_controller(plugin, ControllerArgs{settings, *plant_, loop_});
  }
  std::string error_of(const std::string& plugin, const std::string& yaml) {
    try {
      make(plugin, yaml);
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

TEST_F(PolicyControllersTest, CirlMapsActionsOntoGainsAndRunsThePidLayer) {
  auto cirl = make("cirl", kCirl);
  EXPECT_EQ(cirl->history_depth(), 3u);
  EXPECT_EQ(cirl->signal_names(),
            (std::vector<std::string>{"kp_Cb", "tau_i_Cb", "tau_d_Cb", "kp_V", "tau_i_V", "tau_d_V",
                                      "a0", "a1", "a2", "a3", "a4", "a5"}));
  const ParameterSpace space = cirl->parameter_space();
  ASSERT_EQ(space.size(), 15u * 6u + 6u);
  EXPECT_EQ(space.names[0], "output.weight[0][0]");
  EXPECT_EQ(space.names[90], "output.bias[0]");
  EXPECT_EQ(space.lower[0], -10.0);
  EXPECT_EQ(space.upper[95], 10.0);

  // All zero: a = 0, so every gain is its bounds' midpoint.
  ObservationAtX0 at;
  std::vector<double> inputs = at.previous;
  cirl->compute(at.observation(), inputs);
  const auto signals = cirl->signals();
  EXPECT_EQ(std::vector<double>(signals.begin(), signals.end()),
            (std::vector<double>{10, 10, 0.5, 0.5, 1, 0.1, 0, 0, 0, 0, 0, 0}));
  // First step after reset: only the integral term acts. Tc: 302 + 10/10 * 0.4 * 0.5;
  // Fin: 99 + 0.5/1 * (100 - 102) * 0.5 = 98.5, clamped to the plant's 99.
  EXPECT_DOUBLE_EQ(inputs[0], 302.2);
  EXPECT_DOUBLE_EQ(inputs[1], 99.0);

  // Output bias of kp_Cb at +inf-ish saturates tanh: kp reaches its upper bound exactly.
  std::vector<double> parameters(space.size(), 0.0);
  parameters[90] = 40.0;
  parameters[91] = -40.0;
  cirl->set_parameters(parameters);
  cirl->reset();
  cirl->compute(at.observation(), inputs);
  EXPECT_DOUBLE_EQ(cirl->signals()[0], 25.0);
  EXPECT_DOUBLE_EQ(cirl->signals()[1], 1.0);
  EXPECT_DOUBLE_EQ(cirl->signals()[6], 1.0);
}

TEST_F(PolicyControllersTest, CirlOutputsOutsideTheUnitBoxAreClampedToTheGainBounds) {
  auto linear = make("cirl", std::string(kObservation) + R"(
network: {hidden: [], output_activation: identity}
loops:
  - {measured: Cb, input: Tc, bounds: {kp: [-5, 25], tau_i: [1, 19], tau_d: [0, 1]}}
)");
  std::vector<double> parameters(linear->parameter_space().size(), 0.0);
  parameters[45] = 3.0;  // output.bias[0]: a0 = 3
  linear->set_parameters(parameters);
  ObservationAtX0 at;
  std::vector<double> inputs = at.previous;
  linear->compute(at.observation(), inputs);
  EXPECT_EQ(linear->signals()[0], 25.0);  // kp at its bound
  EXPECT_EQ(linear->signals()[3], 3.0);   // the raw action is what is recorded
}

TEST_F(PolicyControllersTest, CirlLoadsAPolicyFileAndSavesTheReferenceFormat) {
  auto cirl = make("cirl", kPaperCirl + "policy: " + kPolicies + "cirl_dist0.json\n");
  const nlohmann::json saved = cirl->save();
  EXPECT_EQ(saved["activation"], "relu");
  EXPECT_EQ(saved["output_activation"], "tanh");
  ASSERT_EQ(saved["layers"].size(), 3u);
  EXPECT_EQ(saved["layers"][1]["name"], "hidden2");
  EXPECT_EQ(saved["gainsched"]["plugin"], "cirl");
  EXPECT_EQ(saved["gainsched"]["inputs"][0], "Cb[k]");
  EXPECT_EQ(saved["gainsched"]["outputs"][3], "kp_V");

  std::ifstream in(kPolicies + "cirl_dist0.json");
  const nlohmann::json reference = nlohmann::json::parse(in);
  EXPECT_EQ(saved["layers"], reference["layers"]);  // every weight, bit for bit

  auto other = make("cirl", kPaperCirl);
  other->load(saved);
  EXPECT_EQ(other->parameters(), cirl->parameters());
  auto copy = cirl->clone();
  EXPECT_EQ(copy->parameters(), cirl->parameters());
}

TEST_F(PolicyControllersTest, ComputeDoesNotAllocate) {
  auto cirl = make("cirl", kPaperCirl + "policy: " + kPolicies + "cirl_dist0.json\n");
  auto mlp = make("mlp", std::string(kObservation) + R"(
network: {hidden: [128, 128]}
inputs: {Tc: [290, 400], Fin: [99, 105]}
policy: )" + kPolicies + "rl_dist.json\n");
  ObservationAtX0 at;
  const Observation observation = at.observation();
  std::vector<double> inputs = at.previous;
  std::size_t allocations = 0;
  {
    testing::CountAllocations counter;
    for (int i = 0; i < 5; ++i) {
      cirl->compute(observation, inputs);
      mlp->compute(observation, inputs);
    }
    cirl->reset();
    mlp->reset();
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
}

TEST_F(PolicyControllersTest, MlpMapsOutputsOntoInputsInPlantOrder) {
  // Written Fin first: output 0 still drives Tc, the plant's first input.
  auto mlp = make("mlp", std::string(kObservation) + R"(
network: {hidden: []}
inputs: {Fin: [99, 105], Tc: [290, 400]}
)");
  EXPECT_EQ(mlp->signal_names(), (std::vector<std::string>{"a0", "a1"}));
  std::vector<double> parameters(mlp->parameter_space().size(), 0.0);
  ASSERT_EQ(parameters.size(), 2u * 15u + 2u);
  parameters[31] = 40.0;  // output.bias[1]: a1 = tanh(40) = 1
  mlp->set_parameters(parameters);
  ObservationAtX0 at;
  std::vector<double> inputs = at.previous;
  mlp->compute(at.observation(), inputs);
  EXPECT_DOUBLE_EQ(inputs[0], 345.0);  // a0 = 0: the middle of [290, 400]
  EXPECT_DOUBLE_EQ(inputs[1], 105.0);
  EXPECT_EQ(mlp->save()["gainsched"]["outputs"], nlohmann::json::parse(R"(["Tc", "Fin"])"));

  // Inputs not listed keep their previous value.
  auto tc_only = make("mlp", std::string(kObservation) +
                                 "network: {hidden: []}\n"
                                 "inputs: {Tc: [290, 400]}\n");
  inputs = {123.0, 101.5};
  tc_only->compute(at.observation(), inputs);
  EXPECT_DOUBLE_EQ(inputs[0], 345.0);
  EXPECT_DOUBLE_EQ(inputs[1], 101.5);
}

TEST_F(PolicyControllersTest, MlpSaveAndLoadRoundTrip) {
  auto mlp = make("mlp", kMlp);
  std::vector<double> parameters(mlp->parameter_space().size());
  for (std::size_t i = 0; i < parameters.size(); ++i)
    parameters[i] = 0.1 * std::cos(1.0 * i);
  mlp->set_parameters(parameters);
  auto other = make("mlp", kMlp);
  other->load(nlohmann::json::parse(mlp->save().dump()));
  EXPECT_EQ(other->parameters(), parameters);
  nlohmann::json wrong = mlp->save();
  wrong["layers"][0]["bias"] = nlohmann::json::array({0.0});
  EXPECT_THROW(other->load(wrong), ConfigError);
}

TEST_F(PolicyControllersTest, CirlRefusesBadSettings) {
  const std::string loops = R"(
loops:
  - {measured: Cb, input: Tc, bounds: {kp: [-5, 25], tau_i: [1, 19], tau_d: [0, 1]}}
)";
  const std::string network = "network: {hidden: [4]}\n";
  EXPECT_THAT(error_of("cirl", network + loops), HasSubstr("missing required key 'observation'"));
  EXPECT_THAT(error_of("cirl", kObservation + loops), HasSubstr("missing required key 'network'"));
  EXPECT_THAT(error_of("cirl", kObservation + network), HasSubstr("missing required key 'loops'"));
  EXPECT_THAT(error_of("cirl", kObservation + network + "loops: []\n"),
              HasSubstr("loops: expected at least one loop"));
  EXPECT_THAT(error_of("cirl", kObservation + network + loops + "gains: 3\n"),
              HasSubstr("unknown key 'gains'"));
  EXPECT_THAT(error_of("cirl", kObservation + network +
                                   "loops: [{measured: Cb, input: Tc, kp: 3, "
                                   "bounds: {kp: [-5, 25], tau_i: [1, 19], tau_d: [0, 1]}}]\n"),
              HasSubstr("loops[0].kp: cirl loops take no fixed gains (the network sets kp at every "
                        "step within bounds.kp)"));
  EXPECT_THAT(error_of("cirl", kObservation + network +
                                   "loops: [{measured: Cb, input: Tc, "
                                   "bounds: {kp: [-5, 25], tau_i: [1, 19]}}]\n"),
              HasSubstr("loops[0].bounds: missing required key 'tau_d'"));
  EXPECT_THAT(error_of("cirl", kObservation + network +
                                   "loops: [{measured: Cb, input: Tc, "
                                   "bounds: {kp: [25, -5], tau_i: [1, 19], tau_d: [0, 1]}}]\n"),
              HasSubstr("loops[0].bounds.kp: expected low < high, found [25, -5]"));
  EXPECT_THAT(error_of("cirl", kObservation + network +
                                   "loops: [{measured: Cb, input: Tc, "
                                   "bounds: {kp: [-5, 25], tau_i: [0, 19], tau_d: [0, 1]}}]\n"),
              HasSubstr("loops[0].bounds.tau_i: tau_i may reach 0 but tau_i + tau_i_offset must "
                        "stay positive (tau_i_offset is 0)"));
  EXPECT_THAT(error_of("cirl", kObservation + network +
                                   "loops: [{measured: Ca, input: Tc, "
                                   "bounds: {kp: [-5, 25], tau_i: [1, 19], tau_d: [0, 1]}}]\n"),
              HasSubstr("loops[0].measured: 'Ca' is not a controlled variable of the loop"));
  EXPECT_THAT(error_of("cirl", kObservation + network + loops + "weight_bounds: [1, -1]\n"),
              HasSubstr("weight_bounds: expected low < high, found [1, -1]"));
  EXPECT_THAT(error_of("cirl", kObservation + network + loops + "derivative_sign: 0\n"),
              HasSubstr("derivative_sign: expected 1 or -1, found '0'"));
  EXPECT_THAT(error_of("cirl", kObservation +
                                   std::string("network: {hidden: [4], "
                                               "activation: swish}\n") +
                                   loops),
              HasSubstr("network.activation: expected one of identity, relu, tanh, sigmoid, "
                        "found 'swish'"));
  EXPECT_THAT(error_of("cirl", std::string("observation: {history: 0, measurements: "
                                           "{Cb: [0, 1]}}\n") +
                                   network + loops),
              HasSubstr("observation.history: expected a history of at least 1 step, found 0"));
}

TEST_F(PolicyControllersTest, PolicyFileErrorsNameTheSettingAndTheFile) {
  EXPECT_THAT(error_of("cirl", kPaperCirl + "policy: " + kPolicies + "missing.json\n"),
              HasSubstr("policy: cannot open '" + kPolicies + "missing.json'"));
  EXPECT_THAT(error_of("cirl", kPaperCirl + "policy: " + kPolicies + "../cirl_disturbance.yaml\n"),
              HasSubstr("cirl_disturbance.yaml' is not valid JSON"));
  // The CIRL policy has 16-wide hidden layers, the pure RL policy 128.
  EXPECT_THAT(error_of("cirl", kPaperCirl + "policy: " + kPolicies + "rl_dist.json\n"),
              HasSubstr("policy: " + kPolicies +
                        "rl_dist.json: policy JSON: layers[0] ('hidden1'): weight is 128 x 15, "
                        "expected 16 x 15 (out x in)"));
  EXPECT_THAT(error_of("mlp", kMlp + "policy: " + kPolicies + "cirl_dist0.json\n"),
              HasSubstr("policy JSON: expected 1 layers (15 -> 2), found 3"));
}

TEST_F(PolicyControllersTest, MlpRefusesBadSettings) {
  const std::string network = "network: {hidden: [4]}\n";
  EXPECT_THAT(error_of("mlp", kObservation + network), HasSubstr("missing required key 'inputs'"));
  EXPECT_THAT(error_of("mlp", kObservation + network + "inputs: {}\n"),
              HasSubstr("inputs: expected a mapping from input names to [low, high]"));
  EXPECT_THAT(error_of("mlp", kObservation + network + "inputs: [Tc, Fin]\n"),
              HasSubstr("inputs: expected a mapping from input names to [low, high]"));
  EXPECT_THAT(error_of("mlp", kObservation + network + "inputs: {Tk: [290, 400]}\n"),
              HasSubstr("inputs.Tk: the plant has no input named 'Tk'"));
  EXPECT_THAT(error_of("mlp", kObservation + network + "inputs: {Tc: [400, 290]}\n"),
              HasSubstr("inputs.Tc: expected low < high, found [400, 290]"));
  EXPECT_THAT(error_of("mlp", kObservation + network + "inputs: {Tc: [290]}\n"),
              HasSubstr("inputs.Tc: expected [low, high]"));
  EXPECT_THAT(error_of("mlp", kMlp + "loops: []\n"), HasSubstr("unknown key 'loops'"));
  EXPECT_THAT(error_of("mlp", kMlp + "weight_bounds: [0, 0]\n"),
              HasSubstr("weight_bounds: expected low < high, found [0, 0]"));
  EXPECT_THAT(error_of("mlp", std::string("network: {hidden: [4]}\ninputs: {Tc: [290, 400]}\n")),
              HasSubstr("missing required key 'observation'"));
}

}  // namespace
}  // namespace gs
