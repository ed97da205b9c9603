// `parameters:` in scenarios and sub-episodes: the simulated (true) plant's values, fixed or
// drawn per rollout, against the nominal model of `plant.parameters` (docs/uncertainty.md).

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "experiment_sections.hpp"
#include "gainsched/engine/loop/parameter_sampling.hpp"
#include "sdk/plant_variable_names.hpp"

namespace gs::detail {

namespace {

std::string range_text(const ParameterInfo& info) {
  return fmt::format("[{}, {}]", info.lower, info.upper);
}

double read_non_negative(const ConfigNode& node) {
  const double value = node.as_double();
  if (value < 0.0)
    node.fail_expected("a finite, non-negative number");
  return value;
}

// The interval [low, high] of `entry` (each side the declared range's when not given), refused
// when reversed or reaching outside the declared range.
void read_interval(const ConfigNode& entry, const ParameterInfo& info,
                   const std::string& plant_name, bool required, ParameterDistribution& d) {
  const auto side = [&](const char* key, double declared) {
    if (auto node = entry.find(key))
      return node->as_double();
    if (required)
      entry.fail(fmt::format("missing '{}'", key));
    return declared;
  };
  d.low = side("low", info.lower);
  d.high = side("high", info.upper);
  if (d.low > d.high)
    entry.fail(fmt::format("low ({}) is above high ({})", d.low, d.high));
  if (d.low < info.lower || d.high > info.upper) {
    entry.fail(fmt::format(
        "the interval [{}, {}] of parameter '{}' reaches outside its range {} declared by "
        "plant '{}'",
        d.low, d.high, info.name, range_text(info), plant_name));
  }
}

ParameterDistribution read_distribution(const std::string& name, const ConfigNode& entry,
                                        const ParameterInfo& info, const std::string& plant_name,
                                        double nominal) {
  entry.allow_only({"normal", "uniform", "lognormal", "relative"});
  if (entry.keys().size() != 1) {
    entry.fail_expected(
        "one distribution: normal: {mean, std, low?, high?}, uniform: {low, high}, "
        "lognormal: {mu, sigma} or relative: <fraction>");
  }
  ParameterDistribution d;
  d.name = name;
  if (auto normal = entry.find("normal")) {
    normal->allow_only({"mean", "std", "low", "high"});
    d.kind = ParameterDistributionKind::normal;
    d.mean = (*normal)["mean"].as_double();
    d.std_dev = read_non_negative((*normal)["std"]);
    read_interval(*normal, info, plant_name, false, d);
  } else if (auto uniform = entry.find("uniform")) {
    uniform->allow_only({"low", "high"});
    d.kind = ParameterDistributionKind::uniform;
    read_interval(*uniform, info, plant_name, true, d);
  } else if (auto lognormal = entry.find("lognormal")) {
    lognormal->allow_only({"mu", "sigma"});
    d.kind = ParameterDistributionKind::lognormal;
    d.mean = (*lognormal)["mu"].as_double();
    d.std_dev = read_non_negative((*lognormal)["sigma"]);
    d.low = info.lower;
    d.high = info.upper;
  } else {
    // relative: r is a normal of std r x |nominal| around the nominal value (a relative error
    // quoted as one standard deviation), truncated to the declared range.
    d.kind = ParameterDistributionKind::normal;
    d.mean = nominal;
    d.std_dev = std::abs(nominal) * read_non_negative(entry["relative"]);
    d.low = info.lower;
    d.high = info.upper;
  }
  const double mass = truncation_mass(d);
  if (!(mass >= kMinimumTruncationMass)) {
    entry.fail(fmt::format(
        "parameter '{}': the interval [{}, {}] keeps {:.3g} of the distribution, less than "
        "{} (too little to draw from)",
        name, d.low, d.high, mass, kMinimumTruncationMass));
  }
  return d;
}

}  // namespace

void check_parameter_range(const ConfigNode& where, const ParameterInfo& info, double value,
                           const std::string& plant_name) {
  if (!std::isfinite(value) || value < info.lower || value > info.upper) {
    where.fail(fmt::format("parameter '{}' = {} is outside its range {} declared by plant '{}'",
                           info.name, value, range_text(info), plant_name));
  }
}

bool read_parameter_values(const ConfigNode& node, const Plant& plant,
                           const std::string& plant_name, std::vector<double>& values) {
  if (node.is_null())
    return false;
  if (!node.is_map())
    node.fail_expected("a mapping from parameter names to numbers or distributions");
  const auto names = names_of(plant.parameters());
  bool any = false;
  for (const auto& [key, entry] : node.entries()) {
    const std::size_t index = index_in(names, key, entry, "parameter");
    if (entry.is_map())
      continue;
    values[index] = entry.as_double();
    check_parameter_range(entry, plant.parameters()[index], values[index], plant_name);
    any = true;
  }
  return any;
}

std::vector<ParameterDistribution> read_parameter_distributions(
    const ConfigNode& node, const Plant& plant, const std::string& plant_name,
    const std::vector<double>& nominal) {
  std::vector<ParameterDistribution> distributions;
  if (node.is_null() || !node.is_map())
    return distributions;
  const auto names = names_of(plant.parameters());
  for (const auto& [key, entry] : node.entries()) {
    if (!entry.is_map())
      continue;
    const std::size_t index = index_in(names, key, entry, "parameter");
    distributions.push_back(
        read_distribution(key, entry, plant.parameters()[index], plant_name, nominal[index]));
    distributions.back().index = index;
  }
  return distributions;
}

void check_sub_episode_parameters(const ConfigNode& entry, const ConfigNode& scenario) {
  const auto own = entry.find("parameters");
  if (!own || !own->is_map())
    return;
  const auto sampled = scenario.find("parameters");
  for (const auto& [key, value] : own->entries()) {
    if (value.is_map()) {
      value.fail(
          "a distribution is drawn once per rollout, for all the sub-episodes of a scenario: "
          "give it in the scenario's parameters, not a sub-episode's");
    }
    if (sampled && sampled->is_map()) {
      if (auto drawn = sampled->find(key); drawn && drawn->is_map()) {
        value.fail(
            fmt::format("parameter '{}' is drawn per rollout by the scenario's parameters ({}): a "
                        "sub-episode cannot also set it",
                        key, drawn->location()));
      }
    }
  }
}

}  // namespace gs::detail
