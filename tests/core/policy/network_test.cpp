// The SDK's multilayer perceptron: forward pass by hand, parameter layout, JSON and YAML readers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <tuple>

#include "allocation_counter.hpp"
#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/network.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;

// 2 -> 2 -> 1 with
//   W1 = [[1, -1], [0.5, 0.25]], b1 = [0.5, 0.5], W2 = [[2, -0.5]], b2 = [0.25],
// in the flat order: W1 row-major, b1, W2, b2.
const std::vector<double> kSmallParameters{1.0, -1.0, 0.5, 0.25, 0.5, 0.5, 2.0, -0.5, 0.25};

Mlp small(Activation hidden, Activation output) {
  NetworkShape shape;
  shape.hidden = {2};
  shape.activation = hidden;
  shape.output_activation = output;
  Mlp mlp(2, shape, 1);
  mlp.set_parameters(kSmallParameters);
  return mlp;
}

double forward1(Mlp& mlp, std::vector<double> input) {
  double out = 0.0;
  mlp.forward(input, std::span<double>(&out, 1));
  return out;
}

std::string load_error(Mlp& mlp, const nlohmann::json& json) {
  try {
    mlp.load_json(json);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for " << json.dump();
  return "";
}

TEST(Network, ForwardMatchesAHandComputed221Example) {
  // Input [1, 2]: hidden pre-activations [1 - 2 + 0.5, 0.5 + 0.5 + 0.5] = [-0.5, 1.5].
  Mlp relu_identity = small(Activation::relu, Activation::identity);
  EXPECT_DOUBLE_EQ(forward1(relu_identity, {1.0, 2.0}), -0.5);  // 2*0 - 0.5*1.5 + 0.25
  Mlp relu_tanh = small(Activation::relu, Activation::tanh);
  EXPECT_DOUBLE_EQ(forward1(relu_tanh, {1.0, 2.0}), -0.46211715726000974);  // tanh(-0.5)
  Mlp relu_sigmoid = small(Activation::relu, Activation::sigmoid);
  EXPECT_DOUBLE_EQ(forward1(relu_sigmoid, {1.0, 2.0}), 0.3775406687981454);  // 1/(1 + e^0.5)
  // 2 tanh(-0.5) - 0.5 tanh(1.5) + 0.25
  Mlp tanh_identity = small(Activation::tanh, Activation::identity);
  EXPECT_DOUBLE_EQ(forward1(tanh_identity, {1.0, 2.0}), -1.1268084413424526);
}

TEST(Network, ForwardWithoutHiddenLayersIsAffine) {
  NetworkShape shape;
  shape.output_activation = Activation::identity;
  Mlp mlp(3, shape, 2);
  mlp.set_parameters(std::vector<double>{1, 2, 3, 4, 5, 6, 0.5, -0.5});
  std::vector<double> out(2);
  mlp.forward(std::vector<double>{1.0, 0.0, -1.0}, out);
  EXPECT_EQ(out, (std::vector<double>{-1.5, -2.5}));
}

TEST(Network, ForwardDoesNotAllocate) {
  NetworkShape shape;
  shape.hidden = {128, 128};
  Mlp mlp(15, shape, 2);
  std::vector<double> parameters(mlp.parameter_count());
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    parameters[i] = 0.01 * std::sin(static_cast<double>(i));
  }
  mlp.set_parameters(parameters);
  std::vector<double> input(15, 0.3);
  std::vector<double> output(2);
  std::size_t allocations = 0;
  {
    testing::CountAllocations counter;
    for (int i = 0; i < 10; ++i)
      mlp.forward(input, output);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(output[0]));
  // The counter does see allocations made inside the library.
  testing::CountAllocations counter;
  EXPECT_EQ(mlp.parameter_names().size(), mlp.parameter_count());
  EXPECT_GT(counter.count(), 0u);
}

TEST(Network, ParametersAreLayerByLayerWeightsRowMajorThenBiases) {
  Mlp mlp = small(Activation::relu, Activation::tanh);
  EXPECT_EQ(mlp.parameter_count(), 9u);
  EXPECT_EQ(mlp.sizes(), (std::vector<std::size_t>{2, 2, 1}));
  const auto names = mlp.parameter_names();
  EXPECT_EQ(names, (std::vector<std::string>{
                       "hidden1.weight[0][0]", "hidden1.weight[0][1]", "hidden1.weight[1][0]",
                       "hidden1.weight[1][1]", "hidden1.bias[0]", "hidden1.bias[1]",
                       "output.weight[0][0]", "output.weight[0][1]", "output.bias[0]"}));
  const nlohmann::json json = mlp.to_json();
  EXPECT_EQ(json["activation"], "relu");
  EXPECT_EQ(json["output_activation"], "tanh");
  EXPECT_EQ(json["layers"][0]["name"], "hidden1");
  EXPECT_EQ(json["layers"][0]["weight"], nlohmann::json::parse("[[1.0, -1.0], [0.5, 0.25]]"));
  EXPECT_EQ(json["layers"][0]["bias"], nlohmann::json::parse("[0.5, 0.5]"));
  EXPECT_EQ(json["layers"][1]["name"], "output");
  EXPECT_EQ(json["layers"][1]["weight"], nlohmann::json::parse("[[2.0, -0.5]]"));
  EXPECT_EQ(json["layers"][1]["bias"], nlohmann::json::parse("[0.25]"));
}

TEST(Network, FlatParametersRoundTripThroughJson) {
  NetworkShape shape;
  shape.hidden = {4, 3};
  Mlp mlp(5, shape, 2);
  std::vector<double> parameters(mlp.parameter_count());
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    parameters[i] = 1.0 / (1.0 + static_cast<double>(i)) - 0.3;  // not short in decimal
  }
  mlp.set_parameters(parameters);
  const std::vector<double> flat(mlp.parameters().begin(), mlp.parameters().end());
  EXPECT_EQ(flat, parameters);

  Mlp other(5, shape, 2);
  other.load_json(nlohmann::json::parse(mlp.to_json().dump()));  // through text, bit for bit
  const std::vector<double> loaded(other.parameters().begin(), other.parameters().end());
  EXPECT_EQ(loaded, parameters);
}

TEST(Network, LoadsTheReferencePolicies) {
  for (const auto& [file, width, outputs] :
       std::vector<std::tuple<std::string, std::size_t, std::size_t>>{
           {"cirl_dist0.json", 16, 6}, {"cirl_highop0.json", 16, 6}, {"rl_dist.json", 128, 2}}) {
    std::ifstream in(std::string(GAINSCHED_REFERENCE_DIR) + "/cirl-cstr/" + file);
    ASSERT_TRUE(in) << file;
    NetworkShape shape;
    shape.hidden = {width, width};
    Mlp mlp(15, shape, outputs);
    mlp.load_json(nlohmann::json::parse(in));
    EXPECT_EQ(mlp.parameter_count(),
              15 * width + width + width * width + width + width * outputs + outputs);
  }
}

TEST(Network, LoadRefusesJsonOfAnotherShape) {
  Mlp mlp = small(Activation::relu, Activation::tanh);
  const nlohmann::json good = mlp.to_json();

  nlohmann::json missing_layer = good;
  missing_layer["layers"].erase(1);
  EXPECT_EQ(load_error(mlp, missing_layer),
            "policy JSON: expected 2 layers (2 -> 2 -> 1), found 1");

  nlohmann::json transposed = good;
  transposed["layers"][1]["weight"] = nlohmann::json::parse("[[2.0], [-0.5]]");
  EXPECT_EQ(load_error(mlp, transposed),
            "policy JSON: layers[1] ('output'): weight is 2 x 1, expected 1 x 2 (out x in)");

  nlohmann::json short_bias = good;
  short_bias["layers"][0]["bias"] = nlohmann::json::parse("[0.5]");
  EXPECT_EQ(load_error(mlp, short_bias),
            "policy JSON: layers[0] ('hidden1'): bias has 1 entries, expected 2");

  nlohmann::json ragged = good;
  ragged["layers"][0]["weight"][1] = nlohmann::json::parse("[0.5]");
  EXPECT_EQ(load_error(mlp, ragged),
            "policy JSON: layers[0] ('hidden1'): weight row 1 has 1 entries, expected 2");

  nlohmann::json not_a_number = good;
  not_a_number["layers"][0]["bias"][1] = "x";
  EXPECT_EQ(load_error(mlp, not_a_number),
            "policy JSON: layers[0] ('hidden1'): bias[1] is not a number (\"x\")");

  nlohmann::json unknown_activation = good;
  unknown_activation["activation"] = "relu6";
  EXPECT_EQ(load_error(mlp, unknown_activation),
            "policy JSON: activation: unknown activation 'relu6' (expected one of identity, "
            "relu, tanh, sigmoid)");

  nlohmann::json other_activation = good;
  other_activation["output_activation"] = "sigmoid";
  EXPECT_EQ(load_error(mlp, other_activation),
            "policy JSON: output_activation is 'sigmoid', but the network is configured with "
            "'tanh'");

  nlohmann::json unknown_key = good;
  unknown_key["layer"] = 1;
  EXPECT_THAT(load_error(mlp, unknown_key), HasSubstr("policy JSON: unknown key 'layer'"));

  EXPECT_EQ(load_error(mlp, nlohmann::json::array()),
            "policy JSON: expected an object with 'layers', 'activation' and 'output_activation'");

  // A refused file leaves the network as it was.
  EXPECT_EQ(std::vector<double>(mlp.parameters().begin(), mlp.parameters().end()),
            kSmallParameters);
  // Metadata keys are accepted and ignored.
  nlohmann::json with_metadata = good;
  with_metadata["source"] = "somewhere";
  with_metadata["gainsched"] = {{"plugin", "cirl"}};
  EXPECT_NO_THROW(mlp.load_json(with_metadata));
}

TEST(Network, SetParametersChecksSizeAndFiniteness) {
  Mlp mlp = small(Activation::relu, Activation::tanh);
  try {
    mlp.set_parameters(std::vector<double>(8, 0.0));
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "network 2 -> 2 -> 1: expected 9 parameters, got 8");
  }
  std::vector<double> bad = kSmallParameters;
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(mlp.set_parameters(bad), ConfigError);
}

std::string shape_error(const std::string& yaml) {
  try {
    NetworkShape::from_config(ConfigNode::parse(yaml, "network.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for " << yaml;
  return "";
}

TEST(Network, ShapeFromYaml) {
  const NetworkShape shape = NetworkShape::from_config(
      ConfigNode::parse("{hidden: [16, 8], activation: tanh, output_activation: identity}", "t"));
  EXPECT_EQ(shape.hidden, (std::vector<std::size_t>{16, 8}));
  EXPECT_EQ(shape.activation, Activation::tanh);
  EXPECT_EQ(shape.output_activation, Activation::identity);
  const NetworkShape defaults = NetworkShape::from_config(ConfigNode::parse("{hidden: []}", "t"));
  EXPECT_TRUE(defaults.hidden.empty());
  EXPECT_EQ(defaults.activation, Activation::relu);
  EXPECT_EQ(defaults.output_activation, Activation::tanh);

  EXPECT_THAT(
      shape_error("{hidden: [16], activation: relu6}"),
      HasSubstr("activation: expected one of identity, relu, tanh, sigmoid, found 'relu6'"));
  EXPECT_THAT(shape_error("{hidden: [16, 0]}"),
              HasSubstr("hidden[1]: expected a layer width of at least 1, found 0"));
  EXPECT_THAT(shape_error("{hidden: 16}"), HasSubstr("hidden: expected a list of layer widths"));
  EXPECT_THAT(shape_error("{activation: relu}"), HasSubstr("missing required key 'hidden'"));
  EXPECT_THAT(shape_error("{hidden: [16], activations: relu}"),
              HasSubstr("unknown key 'activations'"));
}

// A network is refused, before its parameters are allocated, past kMaxNetworkParameters: a
// mistyped or fuzzed width must not exhaust memory.
TEST(Network, MoreParametersThanTheLimitAreRefusedBeforeAllocating) {
  EXPECT_EQ(kMaxNetworkParameters, 10'000'000u);
  // Exactly at the limit: 10 x (999,999 weights + 1 bias).
  EXPECT_EQ(Mlp(999'999, NetworkShape{}, 10).parameter_count(), 10'000'000u);
  try {
    Mlp(1'000'000, NetworkShape{}, 10);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "network 1000000 -> 10 has 10000010 parameters, more than the limit of 10000000");
  }
  // 10^12 x 10^12 weights do not fit in 64 bits; the count must not wrap around to a small one.
  NetworkShape wide;
  wide.hidden = {1'000'000'000'000};
  try {
    Mlp(1'000'000'000'000, wide, 1);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("has more than 2^64 parameters"));
  }

  // From YAML, the hidden layers alone are checked where the key is known...
  EXPECT_THAT(shape_error("{hidden: [100000, 101]}"),
              HasSubstr("network.yaml:1:10: hidden: hidden layers 100000 -> 101 need 10100101 "
                        "parameters between them, more than the limit of 10000000"));
  EXPECT_THAT(shape_error("{hidden: [4294967296, 4294967296, 4294967296]}"),
              HasSubstr("need more than 2^64 parameters between them"));
  // ... and the network with its inputs and outputs names that key too.
  const NetworkShape shape =
      NetworkShape::from_config(ConfigNode::parse("{hidden: [5000]}", "network.yaml"));
  EXPECT_EQ(shape.origin, "network.yaml:1:10: hidden");
  try {
    Mlp(15, shape, 2000);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    // 5000 x (15 + 1) + 2000 x (5000 + 1)
    EXPECT_STREQ(e.what(),
                 "network.yaml:1:10: hidden: network 15 -> 5000 -> 2000 has 10082000 parameters, "
                 "more than the limit of 10000000");
  }
}

// Where experiment files set layer widths: the cirl and mlp plugins, through the SDK.
TEST(Network, ThePolicyPluginsRefuseANetworkOverTheLimitNamingTheKey) {
  // Loading checks every controller, so the error comes out of parse().
  const auto error_of = [](const std::string& controller) -> std::string {
    try {
      const auto experiment =
          Experiment::parse("preset: paper\ncontrollers:\n  " + controller, "big.yaml");
      (void)experiment->create_controller(controller.substr(0, controller.find(':')));
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected a ConfigError for " << controller;
    return "";
  };
  // The paper's pure RL observes 15 features and sets 2 inputs: 700000 x 16 + 2 x 700001.
  EXPECT_THAT(error_of("big_mlp: {plugin: mlp, settings: {network: {hidden: [700000]}}}"),
              HasSubstr("controllers.big_mlp.settings.network.hidden: network 15 -> 700000 -> 2 "
                        "has 12600002 parameters, more than the limit of 10000000"));
  EXPECT_THAT(error_of("big_cirl: {plugin: cirl, settings: {network: {hidden: [5000, 5000]}}}"),
              HasSubstr("controllers.big_cirl.settings.network.hidden: hidden layers 5000 -> 5000 "
                        "need 25005000 parameters between them"));
}

}  // namespace
}  // namespace gs
