#include "gainsched/network.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <Eigen/Core>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"

namespace gs {

namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Scalar std:: functions (activation.hpp) rather than Eigen's vectorised ones: Eigen
// approximates tanh, and the reference's policies are evaluated with the C library's.
void activate(Activation activation, double* values, std::size_t count) {
  if (activation == Activation::identity)
    return;
  for (std::size_t i = 0; i < count; ++i)
    values[i] = gs::activate(activation, values[i]);
}

std::string shape_text(const std::vector<std::size_t>& sizes) {
  return fmt::format("{}", fmt::join(sizes, " -> "));
}

// Reads `json[key]` as an activation name and checks it against the configured one.
void check_activation(const nlohmann::json& json, const char* key, Activation configured) {
  if (!json.contains(key))
    return;
  const auto& value = json[key];
  if (!value.is_string()) {
    throw ConfigError(fmt::format("policy JSON: {} must be a string, found {}", key, value.dump()));
  }
  Activation found{};
  try {
    found = parse_activation(value.get<std::string>());
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("policy JSON: {}: {}", key, e.what()));
  }
  if (found != configured) {
    throw ConfigError(
        fmt::format("policy JSON: {} is '{}', but the network is configured with '{}'", key,
                    activation_name(found), activation_name(configured)));
  }
}

// The parameter count (weights and biases) of the layers `sizes` describes; nullopt when it does
// not fit in a size_t (hidden: [18446744073709551615, 2] would wrap around to a small number).
std::optional<std::size_t> parameter_count_of(const std::vector<std::size_t>& sizes) {
  std::size_t count = 0;
  for (std::size_t layer = 0; layer + 1 < sizes.size(); ++layer) {
    std::size_t weights = 0;
    if (__builtin_mul_overflow(sizes[layer + 1], sizes[layer], &weights) ||
        __builtin_add_overflow(count, weights, &count) ||
        __builtin_add_overflow(count, sizes[layer + 1], &count)) {
      return std::nullopt;
    }
  }
  return count;
}

std::string parameter_count_text(const std::optional<std::size_t>& count) {
  return count ? fmt::format("{} parameters", *count) : std::string("more than 2^64 parameters");
}

bool over_limit(const std::optional<std::size_t>& count) {
  return !count || *count > kMaxNetworkParameters;
}

}  // namespace

NetworkShape NetworkShape::from_config(const ConfigNode& node) {
  node.allow_only({"hidden", "activation", "output_activation"});
  NetworkShape shape;
  const ConfigNode hidden = node["hidden"];
  if (!hidden.is_sequence())
    hidden.fail_expected("a list of layer widths, such as [16, 16]");
  for (std::size_t i = 0; i < hidden.size(); ++i) {
    const ConfigNode width = hidden.at(i);
    shape.hidden.push_back(width.as_size());
    if (shape.hidden.back() == 0)
      width.fail("expected a layer width of at least 1, found 0");
  }
  // The weights between hidden layers are known here, where the key can be named; Mlp's
  // constructor adds the input and output layers and checks the whole again.
  const auto between = parameter_count_of(shape.hidden);
  if (over_limit(between)) {
    hidden.fail(fmt::format(
        "hidden layers {} need {} between them, more than the limit of {} "
        "for a network",
        shape_text(shape.hidden), parameter_count_text(between), kMaxNetworkParameters));
  }
  shape.origin = fmt::format("{}: {}", hidden.location(), hidden.path());
  const auto read = [&](const char* key, Activation& into) {
    if (auto value = node.find(key)) {
      into = parse_activation(value->as_choice({"identity", "relu", "tanh", "sigmoid"}));
    }
  };
  read("activation", shape.activation);
  read("output_activation", shape.output_activation);
  return shape;
}

Mlp::Mlp(std::size_t inputs, const NetworkShape& shape, std::size_t outputs) : shape_(shape) {
  sizes_.push_back(inputs);
  sizes_.insert(sizes_.end(), shape.hidden.begin(), shape.hidden.end());
  sizes_.push_back(outputs);
  if (std::find(sizes_.begin(), sizes_.end(), std::size_t{0}) != sizes_.end()) {
    throw ConfigError(
        fmt::format("a network needs every layer at least 1 wide, found {}", shape_text(sizes_)));
  }
  // Before any allocation: a fuzzed or mistyped width must not exhaust memory.
  const auto total = parameter_count_of(sizes_);
  if (over_limit(total)) {
    throw ConfigError(fmt::format("{}{}network {} has {}, more than the limit of {}", shape_.origin,
                                  shape_.origin.empty() ? "" : ": ", shape_text(sizes_),
                                  parameter_count_text(total), kMaxNetworkParameters));
  }
  std::size_t count = 0;
  for (std::size_t layer = 0; layer + 1 < sizes_.size(); ++layer) {
    offsets_.push_back(count);
    count += sizes_[layer + 1] * sizes_[layer] + sizes_[layer + 1];
  }
  parameters_.assign(count, 0.0);
  const std::size_t widest = *std::max_element(sizes_.begin(), sizes_.end());
  scratch_a_.assign(widest, 0.0);
  scratch_b_.assign(widest, 0.0);
}

std::string Mlp::layer_name(std::size_t layer) const {
  return layer + 1 == layer_count() ? std::string("output") : fmt::format("hidden{}", layer + 1);
}

void Mlp::set_parameters(std::span<const double> values) {
  if (values.size() != parameters_.size()) {
    throw ConfigError(fmt::format("network {}: expected {} parameters, got {}", shape_text(sizes_),
                                  parameters_.size(), values.size()));
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw ConfigError(fmt::format("network parameter {} is not finite ({})", i, values[i]));
    }
  }
  std::copy(values.begin(), values.end(), parameters_.begin());
}

std::vector<std::string> Mlp::parameter_names() const {
  std::vector<std::string> names;
  names.reserve(parameters_.size());
  for (std::size_t layer = 0; layer < layer_count(); ++layer) {
    const std::string name = layer_name(layer);
    for (std::size_t r = 0; r < sizes_[layer + 1]; ++r) {
      for (std::size_t c = 0; c < sizes_[layer]; ++c) {
        names.push_back(fmt::format("{}.weight[{}][{}]", name, r, c));
      }
    }
    for (std::size_t r = 0; r < sizes_[layer + 1]; ++r) {
      names.push_back(fmt::format("{}.bias[{}]", name, r));
    }
  }
  return names;
}

void Mlp::forward(std::span<const double> input, std::span<double> output) {
  if (input.size() != input_size() || output.size() != output_size()) {
    throw Error(fmt::format("network {}: forward() given {} inputs and {} outputs",
                            shape_text(sizes_), input.size(), output.size()));
  }
  const double* x = input.data();
  for (std::size_t layer = 0; layer < layer_count(); ++layer) {
    const auto in = static_cast<Eigen::Index>(sizes_[layer]);
    const auto out = static_cast<Eigen::Index>(sizes_[layer + 1]);
    const bool last = layer + 1 == layer_count();
    double* y = last ? output.data() : (layer % 2 == 0 ? scratch_a_.data() : scratch_b_.data());
    Eigen::Map<const RowMajorMatrix> weight(parameters_.data() + weight_offset(layer), out, in);
    Eigen::Map<const Eigen::VectorXd> bias(parameters_.data() + bias_offset(layer), out);
    Eigen::Map<const Eigen::VectorXd> from(x, in);
    Eigen::Map<Eigen::VectorXd> to(y, out);
    to.noalias() = weight * from;
    to += bias;
    activate(last ? shape_.output_activation : shape_.activation, y, sizes_[layer + 1]);
    x = y;
  }
}

nlohmann::json Mlp::to_json() const {
  nlohmann::json layers = nlohmann::json::array();
  for (std::size_t layer = 0; layer < layer_count(); ++layer) {
    const std::size_t in = sizes_[layer];
    const std::size_t out = sizes_[layer + 1];
    nlohmann::json weight = nlohmann::json::array();
    for (std::size_t r = 0; r < out; ++r) {
      const double* row = parameters_.data() + weight_offset(layer) + r * in;
      weight.push_back(std::vector<double>(row, row + in));
    }
    const double* bias = parameters_.data() + bias_offset(layer);
    layers.push_back({{"name", layer_name(layer)},
                      {"weight", std::move(weight)},
                      {"bias", std::vector<double>(bias, bias + out)}});
  }
  return nlohmann::json{{"activation", activation_name(shape_.activation)},
                        {"output_activation", activation_name(shape_.output_activation)},
                        {"layers", std::move(layers)}};
}

void Mlp::load_json(const nlohmann::json& json) {
  if (!json.is_object()) {
    throw ConfigError(
        "policy JSON: expected an object with 'layers', 'activation' and "
        "'output_activation'");
  }
  for (const auto& item : json.items()) {
    // Not a structured binding: clang before 16 cannot capture one in the lambda below.
    const std::string& key = item.key();
    static const std::array<const char*, 5> known{"activation", "output_activation", "layers",
                                                  "source", "gainsched"};
    if (std::find_if(known.begin(), known.end(), [&](const char* k) { return key == k; }) ==
        known.end()) {
      throw ConfigError(
          fmt::format("policy JSON: unknown key '{}' (expected: {})", key, fmt::join(known, ", ")));
    }
  }
  check_activation(json, "activation", shape_.activation);
  check_activation(json, "output_activation", shape_.output_activation);
  if (!json.contains("layers") || !json["layers"].is_array()) {
    throw ConfigError("policy JSON: expected a 'layers' array");
  }
  const auto& layers = json["layers"];
  if (layers.size() != layer_count()) {
    throw ConfigError(fmt::format("policy JSON: expected {} layers ({}), found {}", layer_count(),
                                  shape_text(sizes_), layers.size()));
  }
  // Read into a copy so that a bad file leaves the network as it was.
  std::vector<double> values(parameters_.size());
  for (std::size_t layer = 0; layer < layer_count(); ++layer) {
    const auto& entry = layers[layer];
    const std::size_t in = sizes_[layer];
    const std::size_t out = sizes_[layer + 1];
    std::string where = fmt::format("layers[{}]", layer);
    if (entry.is_object() && entry.contains("name") && entry["name"].is_string()) {
      where += fmt::format(" ('{}')", entry["name"].get<std::string>());
    }
    if (!entry.is_object() || !entry.contains("weight") || !entry.contains("bias")) {
      throw ConfigError(
          fmt::format("policy JSON: {}: expected an object with 'weight' and 'bias'", where));
    }
    const auto& weight = entry["weight"];
    const auto& bias = entry["bias"];
    if (!weight.is_array() || !bias.is_array()) {
      throw ConfigError(fmt::format("policy JSON: {}: 'weight' and 'bias' must be arrays", where));
    }
    // Name the found shape as a whole (rows x columns of the first row) before any detail, so a
    // transposed matrix reads as one.
    const std::size_t found_columns =
        !weight.empty() && weight[0].is_array() ? weight[0].size() : 0;
    if (weight.size() != out || found_columns != in) {
      throw ConfigError(
          fmt::format("policy JSON: {}: weight is {} x {}, expected {} x {} (out x in)", where,
                      weight.size(), found_columns, out, in));
    }
    if (bias.size() != out) {
      throw ConfigError(fmt::format("policy JSON: {}: bias has {} entries, expected {}", where,
                                    bias.size(), out));
    }
    double* w = values.data() + weight_offset(layer);
    for (std::size_t r = 0; r < out; ++r) {
      const auto& row = weight[r];
      if (!row.is_array() || row.size() != in) {
        throw ConfigError(fmt::format("policy JSON: {}: weight row {} has {} entries, expected {}",
                                      where, r, row.is_array() ? row.size() : 0, in));
      }
      for (std::size_t c = 0; c < in; ++c) {
        if (!row[c].is_number()) {
          throw ConfigError(fmt::format("policy JSON: {}: weight[{}][{}] is not a number ({})",
                                        where, r, c, row[c].dump()));
        }
        w[r * in + c] = row[c].get<double>();
      }
    }
    double* b = values.data() + bias_offset(layer);
    for (std::size_t r = 0; r < out; ++r) {
      if (!bias[r].is_number()) {
        throw ConfigError(fmt::format("policy JSON: {}: bias[{}] is not a number ({})", where, r,
                                      bias[r].dump()));
      }
      b[r] = bias[r].get<double>();
    }
  }
  set_parameters(values);
}

nlohmann::json read_json_file(const ConfigNode& node) {
  const std::filesystem::path file = node.resolve_path(node.as_string());
  std::ifstream in(file);
  if (!in)
    node.fail(fmt::format("cannot open '{}'", file.string()));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    node.fail(fmt::format("'{}' is not valid JSON: {}", file.string(), e.what()));
  }
}

}  // namespace gs
