#include "gainsched/plant.hpp"

#include <string_view>
#include <unordered_set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/error.hpp"

namespace gs {
namespace {

template <class Info>
std::size_t index_of(const std::vector<Info>& variables, std::string_view name,
                     std::string_view what) {
  for (std::size_t i = 0; i < variables.size(); ++i) {
    if (variables[i].name == name)
      return i;
  }
  std::vector<std::string> names;
  for (const auto& v : variables)
    names.push_back(v.name);
  throw ConfigError(
      fmt::format("the plant has no {} named '{}'; its {}s are: {}", what, name, what,
                  names.empty() ? "(none)" : fmt::format("{}", fmt::join(names, ", "))));
}

template <class Info>
void refuse_duplicate(const std::vector<Info>& variables, const std::string& name) {
  for (const auto& v : variables) {
    if (v.name == name)
      throw Error(fmt::format("plant declares '{}' twice", name));
  }
}

}  // namespace

bool is_time_unit(std::string_view unit) {
  for (std::string_view known : kTimeUnits) {
    if (unit == known)
      return true;
  }
  return false;
}

Plant::Plant() = default;
Plant::~Plant() = default;

bool Plant::has_jacobian() const {
  return false;
}

void Plant::jacobian(double, std::span<const double>, const PlantInputs&, std::span<double>) const {
  throw Error("this plant has no analytic Jacobian (has_jacobian() is false)");
}

bool Plant::has_input_jacobian() const {
  return false;
}

void Plant::input_jacobian(double, std::span<const double>, const PlantInputs&,
                           std::span<double>) const {
  throw Error("this plant has no analytic input Jacobian (has_input_jacobian() is false)");
}

std::size_t Plant::state_index(std::string_view name) const {
  return index_of(states_, name, "state");
}
std::size_t Plant::input_index(std::string_view name) const {
  return index_of(inputs_, name, "input");
}
std::size_t Plant::disturbance_index(std::string_view name) const {
  return index_of(disturbances_, name, "disturbance");
}
std::size_t Plant::parameter_index(std::string_view name) const {
  return index_of(parameters_, name, "parameter");
}

std::vector<double> Plant::default_initial_state() const {
  std::vector<double> values;
  for (const auto& s : states_)
    values.push_back(s.initial);
  return values;
}
std::vector<double> Plant::nominal_inputs() const {
  std::vector<double> values;
  for (const auto& u : inputs_)
    values.push_back(u.nominal);
  return values;
}
std::vector<double> Plant::nominal_disturbances() const {
  std::vector<double> values;
  for (const auto& d : disturbances_)
    values.push_back(d.nominal);
  return values;
}
std::vector<double> Plant::default_parameters() const {
  std::vector<double> values;
  for (const auto& p : parameters_)
    values.push_back(p.default_value);
  return values;
}

std::size_t Plant::declare_state(StateInfo info) {
  refuse_duplicate(states_, info.name);
  states_.push_back(std::move(info));
  return states_.size() - 1;
}
std::size_t Plant::declare_input(InputInfo info) {
  refuse_duplicate(inputs_, info.name);
  if (!(info.lower <= info.upper)) {
    throw Error(fmt::format("input '{}' declared with lower bound {} above upper bound {}",
                            info.name, info.lower, info.upper));
  }
  inputs_.push_back(std::move(info));
  return inputs_.size() - 1;
}
std::size_t Plant::declare_disturbance(DisturbanceInfo info) {
  refuse_duplicate(disturbances_, info.name);
  disturbances_.push_back(std::move(info));
  return disturbances_.size() - 1;
}
std::size_t Plant::declare_parameter(ParameterInfo info) {
  refuse_duplicate(parameters_, info.name);
  parameters_.push_back(std::move(info));
  return parameters_.size() - 1;
}

void Plant::declare_parameters(std::vector<ParameterInfo> infos) {
  std::unordered_set<std::string_view> names;
  names.reserve(parameters_.size() + infos.size());
  for (const auto& p : parameters_)
    names.insert(p.name);
  for (const auto& p : infos) {
    if (!names.insert(p.name).second)
      throw Error(fmt::format("plant declares '{}' twice", p.name));
  }
  parameters_.reserve(parameters_.size() + infos.size());
  for (auto& p : infos)
    parameters_.push_back(std::move(p));
}

}  // namespace gs
