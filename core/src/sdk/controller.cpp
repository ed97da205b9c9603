#include "gainsched/controller.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"

namespace gs {

std::size_t ControlLoop::controlled_index(const std::string& name, const ConfigNode& where) const {
  auto it = std::find(controlled_names.begin(), controlled_names.end(), name);
  if (it == controlled_names.end()) {
    where.fail(fmt::format("'{}' is not a controlled variable of the loop (loop.controlled: {})",
                           name, fmt::join(controlled_names, ", ")));
  }
  return static_cast<std::size_t>(it - controlled_names.begin());
}

Controller::~Controller() = default;

std::size_t Controller::history_depth() const {
  return 1;
}
std::optional<std::vector<std::size_t>> Controller::observed_states() const {
  return std::nullopt;
}
std::vector<std::string> Controller::signal_names() const {
  return {};
}
std::span<const double> Controller::signals() const {
  return {};
}
nlohmann::json Controller::statistics() const {
  return nlohmann::json::object();
}

nlohmann::json Controller::save() const {
  const ParameterSpace space = parameter_space();
  const std::vector<double> values = parameters();
  nlohmann::json named = nlohmann::json::object();
  for (std::size_t i = 0; i < space.size(); ++i)
    named[space.names[i]] = values[i];
  return nlohmann::json{{"parameters", named}};
}

void Controller::load(const nlohmann::json& saved) {
  const ParameterSpace space = parameter_space();
  if (!saved.is_object() || !saved.contains("parameters") || !saved["parameters"].is_object()) {
    throw ConfigError("policy JSON: expected an object with a 'parameters' object");
  }
  const auto& named = saved["parameters"];
  std::vector<double> values(space.size());
  for (std::size_t i = 0; i < space.size(); ++i) {
    if (!named.contains(space.names[i]) || !named[space.names[i]].is_number()) {
      throw ConfigError(
          fmt::format("policy JSON: parameters.{} is missing or not a number", space.names[i]));
    }
    values[i] = named[space.names[i]].get<double>();
  }
  for (const auto& [key, value] : named.items()) {
    if (std::find(space.names.begin(), space.names.end(), key) == space.names.end()) {
      throw ConfigError(fmt::format("policy JSON: unknown parameter '{}' (expected: {})", key,
                                    fmt::join(space.names, ", ")));
    }
  }
  set_parameters(values);
}

}  // namespace gs
