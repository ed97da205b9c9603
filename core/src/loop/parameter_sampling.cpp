#include "gainsched/engine/loop/parameter_sampling.hpp"

#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {
namespace {

double normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

// At kMinimumTruncationMass a miss happens with probability 0.99, so this many misses in a row
// happen with probability below 1e-40: only a truncation refused at loading gets here.
constexpr int kMaxRedraws = 10'000;

}  // namespace

double truncation_mass(const ParameterDistribution& d) {
  switch (d.kind) {
    case ParameterDistributionKind::uniform:
      return 1.0;
    case ParameterDistributionKind::normal:
      if (d.std_dev == 0.0)
        return d.mean >= d.low && d.mean <= d.high ? 1.0 : 0.0;
      return normal_cdf((d.high - d.mean) / d.std_dev) - normal_cdf((d.low - d.mean) / d.std_dev);
    case ParameterDistributionKind::lognormal: {
      const double log_low = d.low > 0.0 ? std::log(d.low) : -INFINITY;
      const double log_high = d.high > 0.0 ? std::log(d.high) : -INFINITY;
      if (d.std_dev == 0.0)
        return d.mean >= log_low && d.mean <= log_high ? 1.0 : 0.0;
      return normal_cdf((log_high - d.mean) / d.std_dev) -
             normal_cdf((log_low - d.mean) / d.std_dev);
    }
  }
  return 0.0;
}

double draw_parameter(const ParameterDistribution& d, Random& random) {
  if (d.kind == ParameterDistributionKind::uniform)
    return random.uniform(d.low, d.high);
  for (int attempt = 0; attempt < kMaxRedraws; ++attempt) {
    const double z = d.mean + d.std_dev * random.normal();
    const double value = d.kind == ParameterDistributionKind::lognormal ? std::exp(z) : z;
    if (value >= d.low && value <= d.high)
      return value;
  }
  throw Error(fmt::format(
      "parameter '{}': no value within [{}, {}] in {} draws (the truncation keeps too little "
      "of the distribution)",
      d.name, d.low, d.high, kMaxRedraws));
}

void draw_parameters(std::span<const ParameterDistribution> distributions, std::uint64_t seed,
                     std::span<double> drawn) {
  Random random(derive_seed(seed, {kParameterStream}));
  for (std::size_t i = 0; i < distributions.size(); ++i)
    drawn[i] = draw_parameter(distributions[i], random);
}

std::vector<std::size_t> varied_parameters(const Scenario& scenario,
                                           std::span<const double> nominal) {
  std::vector<bool> varied(nominal.size(), false);
  for (const ParameterDistribution& d : scenario.sampled_parameters) {
    if (d.index < varied.size())
      varied[d.index] = true;
  }
  for (const SubEpisode& sub : scenario.sub_episodes) {
    for (std::size_t i = 0; i < sub.parameters.size() && i < varied.size(); ++i) {
      // Bitwise: a value the file gives that differs from the nominal only in its sign of
      // zero is still another value.
      if (std::memcmp(&sub.parameters[i], &nominal[i], sizeof(double)) != 0)
        varied[i] = true;
    }
  }
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < varied.size(); ++i) {
    if (varied[i])
      indices.push_back(i);
  }
  return indices;
}

nlohmann::json drawn_parameters_to_json(const Scenario& scenario,
                                        const std::vector<std::vector<double>>& rollouts) {
  if (scenario.sampled_parameters.empty())
    return nullptr;
  nlohmann::json names = nlohmann::json::array();
  for (const ParameterDistribution& d : scenario.sampled_parameters)
    names.push_back(d.name);
  return {{"names", std::move(names)}, {"rollouts", rollouts}};
}

}  // namespace gs
