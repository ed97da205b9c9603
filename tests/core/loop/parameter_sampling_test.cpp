// Drawing a rollout's plant (parameter_sampling.hpp): 10,000 draws of each distribution have the
// mean and standard deviation of its closed form within 3 standard errors, a truncation is never
// left, and the draws are a function of the seed alone.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "gainsched/engine/loop/parameter_sampling.hpp"

namespace gs {
namespace {

constexpr std::size_t kDraws = 10'000;

struct Moments {
  double mean = 0.0;
  double std_dev = 0.0;
  double low = INFINITY;
  double high = -INFINITY;
};

Moments sample(const ParameterDistribution& d) {
  Random random(derive_seed(20261222, {kParameterStream}));
  std::vector<double> values(kDraws);
  Moments m;
  for (double& v : values) {
    v = draw_parameter(d, random);
    m.mean += v;
    m.low = std::min(m.low, v);
    m.high = std::max(m.high, v);
  }
  m.mean /= kDraws;
  for (const double v : values)
    m.std_dev += (v - m.mean) * (v - m.mean);
  m.std_dev = std::sqrt(m.std_dev / (kDraws - 1));
  return m;
}

// The sample mean within 3 standard errors (sigma / sqrt(n)) and the sample standard deviation
// within 3 of its own (about sigma * sqrt((kurtosis - 1) / (4 n)); `excess` the excess kurtosis).
void expect_moments(const Moments& m, double mean, double std_dev, double excess) {
  const double n = kDraws;
  EXPECT_NEAR(m.mean, mean, 3.0 * std_dev / std::sqrt(n));
  EXPECT_NEAR(m.std_dev, std_dev, 3.0 * std_dev * std::sqrt((excess + 2.0) / (4.0 * n)));
}

double phi(double z) {
  return std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
}
double cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

TEST(ParameterSampling, NormalHasItsMeanAndStd) {
  const ParameterDistribution d{
      .name = "UA", .kind = ParameterDistributionKind::normal, .mean = 5e4, .std_dev = 5e3};
  expect_moments(sample(d), 5e4, 5e3, 0.0);
}

TEST(ParameterSampling, UniformHasItsMeanAndStd) {
  const ParameterDistribution d{
      .name = "k0", .kind = ParameterDistributionKind::uniform, .low = 0.9, .high = 1.1};
  const Moments m = sample(d);
  expect_moments(m, 1.0, 0.2 / std::sqrt(12.0), -1.2);
  EXPECT_GE(m.low, 0.9);
  EXPECT_LT(m.high, 1.1);
}

TEST(ParameterSampling, LognormalHasItsMeanAndStd) {
  const double mu = 2.0;
  const double sigma = 0.1;
  const ParameterDistribution d{.name = "tau",
                                .kind = ParameterDistributionKind::lognormal,
                                .mean = mu,
                                .std_dev = sigma,
                                .low = 0.0};
  const double s2 = sigma * sigma;
  const double excess = std::exp(4 * s2) + 2 * std::exp(3 * s2) + 3 * std::exp(2 * s2) - 6;
  expect_moments(sample(d), std::exp(mu + s2 / 2),
                 std::sqrt((std::exp(s2) - 1) * std::exp(2 * mu + s2)), excess);
}

TEST(ParameterSampling, TruncatedNormalStaysInsideAndHasItsMoments) {
  // Truncated to [mean - 0.5 std, mean + 2 std]: the closed-form moments of a truncated normal.
  const double a = -0.5;
  const double b = 2.0;
  const ParameterDistribution d{.name = "UA",
                                .kind = ParameterDistributionKind::normal,
                                .mean = 10.0,
                                .std_dev = 2.0,
                                .low = 10.0 + 2.0 * a,
                                .high = 10.0 + 2.0 * b};
  const Moments m = sample(d);
  EXPECT_GE(m.low, d.low);
  EXPECT_LE(m.high, d.high);
  const double z = cdf(b) - cdf(a);
  const double shift = (phi(a) - phi(b)) / z;
  const double variance = 1.0 + (a * phi(a) - b * phi(b)) / z - shift * shift;
  EXPECT_NEAR(truncation_mass(d), z, 1e-15);
  // A truncated normal's excess kurtosis is below the normal's 0 here; 0 bounds its error.
  expect_moments(m, 10.0 + 2.0 * shift, 2.0 * std::sqrt(variance), 0.0);
}

TEST(ParameterSampling, TheDrawsAreAFunctionOfTheSeedAlone) {
  const std::vector<ParameterDistribution> ds{{.name = "a",
                                               .index = 0,
                                               .kind = ParameterDistributionKind::normal,
                                               .mean = 1.0,
                                               .std_dev = 0.1},
                                              {.name = "b",
                                               .index = 3,
                                               .kind = ParameterDistributionKind::uniform,
                                               .low = 2.0,
                                               .high = 3.0}};
  std::vector<double> first(2);
  std::vector<double> again(2);
  std::vector<double> other(2);
  draw_parameters(ds, 7, first);
  draw_parameters(ds, 8, other);
  draw_parameters(ds, 7, again);
  EXPECT_EQ(first, again);
  EXPECT_NE(first[0], other[0]);
  Random random(derive_seed(7, {kParameterStream}));
  EXPECT_EQ(first[0], 1.0 + 0.1 * random.normal());
}

TEST(ParameterSampling, AStdOfZeroIsTheMean) {
  const ParameterDistribution d{
      .name = "a", .kind = ParameterDistributionKind::normal, .mean = 3.5, .std_dev = 0.0};
  Random random(1);
  EXPECT_EQ(draw_parameter(d, random), 3.5);
  EXPECT_EQ(truncation_mass(d), 1.0);
}

}  // namespace
}  // namespace gs
