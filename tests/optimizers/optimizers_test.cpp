// The optimizer plugins (pso, de, pagmo) through the loader and an ask/tell driver: convergence on
// sphere, Rosenbrock and a bound-constrained sphere, determinism, the budget, the box, bad
// settings.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs {
namespace {

using ::testing::HasSubstr;
using Cost = std::function<double(const Candidate&)>;

double sphere(const Candidate& x) {
  // Shifted off the origin so that PSO's default initial range does not start on the optimum.
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = x[i] - 0.1 * static_cast<double>(i + 1);
    sum += d * d;
  }
  return sum;
}

double rosenbrock(const Candidate& x) {
  return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
}

// Optimum (3, -3, ...) outside the box [-1, 1]^n: the best point is the corner (1, -1, ...),
// with cost 4 per coordinate.
double outside_sphere(const Candidate& x) {
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double c = i % 2 == 0 ? 3.0 : -3.0;
    sum += (x[i] - c) * (x[i] - c);
  }
  return sum;
}

SearchBox cube(std::size_t n, double low, double high) {
  return SearchBox{std::vector<double>(n, low), std::vector<double>(n, high)};
}

struct RunResult {
  std::vector<Candidate> history;
  std::vector<std::size_t> batch_sizes;
  Candidate best;
  double best_cost = 0.0;
  std::size_t evaluations = 0;
};

bool has_plugin(const std::string& name) {
  try {
    PluginLoader loader;
    loader.find(PluginKind::optimizer, name);
    return true;
  } catch (const PluginNotFoundError&) {
    return false;
  }
}

RunResult drive(const std::string& plugin, const std::string& settings_yaml, const SearchBox& box,
                std::uint64_t seed, std::size_t budget, const Cost& cost) {
  PluginLoader loader;
  const ConfigNode settings = ConfigNode::parse(settings_yaml, "test.yaml");
  auto optimizer = loader.create_optimizer(plugin, OptimizerArgs{settings});
  optimizer->start(box, seed, budget);
  RunResult run;
  while (!optimizer->finished()) {
    const std::vector<Candidate> batch = optimizer->ask();
    if (batch.empty())
      break;
    std::vector<double> costs;
    for (const auto& x : batch) {
      EXPECT_EQ(x.size(), box.dimension());
      for (std::size_t i = 0; i < x.size(); ++i) {
        EXPECT_GE(x[i], box.lower[i]) << plugin << " left the box";
        EXPECT_LE(x[i], box.upper[i]) << plugin << " left the box";
      }
      costs.push_back(cost(x));
      run.history.push_back(x);
    }
    run.batch_sizes.push_back(batch.size());
    optimizer->tell(batch, costs);
    EXPECT_LE(optimizer->evaluations(), budget);
    EXPECT_EQ(optimizer->evaluations(), run.history.size());
  }
  run.best = optimizer->best_candidate();
  run.best_cost = optimizer->best_cost();
  run.evaluations = optimizer->evaluations();
  return run;
}

struct Case {
  std::string label;
  std::string plugin;
  std::string settings;
  std::size_t population;  // the batch size of every generation
  // Thresholds on the best cost over seeds 1..5: about ten times the worst measured figure
  // (pagmo 2.18, libstdc++), so a regression shows while the seeds' spread does not.
  double sphere;      // 6-D, box [-5, 5], 6000 evaluations (pso: its paper budget, 4530)
  double rosenbrock;  // 2-D, box [-2, 2], 3000 evaluations
  double bound;       // 4-D, optimum outside [-1, 1]: excess over the corner's cost 16
};

std::ostream& operator<<(std::ostream& out, const Case& c) {
  return out << c.label;
}

// Measured worst of seeds 1..5 (sphere, Rosenbrock, bound): pso 4e-26, 4e-5, 0; de 1.9e-6,
// 2e-20, 0; cmaes 9e-32, 0, 0; xnes 6.4e-12, 6e-30, 0; sade 6e-20, 1.6e-16, 2.4e-5;
// de1220 2.2e-22, 7.4e-17, 3.9e-5; pso_gen 3.7e-13, 1.8e-4, 0.
const std::vector<Case> kCases = {
    {"pso", "pso", "{initial_range: [-1, 1]}", 30, 1e-20, 1e-3, 1e-12},
    // population 15 * dimension; tol 0 so the run spends its budget
    {"de", "de", "{tol: 0}", 0, 1e-5, 1e-12, 1e-12},
    {"cmaes", "pagmo", "{algorithm: cmaes, population: 20, ftol: 0, xtol: 0}", 20, 1e-20, 1e-12,
     1e-12},
    {"xnes", "pagmo", "{algorithm: xnes, population: 20, ftol: 0, xtol: 0}", 20, 1e-10, 1e-12,
     1e-12},
    {"sade", "pagmo", "{algorithm: sade, population: 20, ftol: 0, xtol: 0}", 20, 1e-14, 1e-12,
     1e-3},
    {"de1220", "pagmo", "{algorithm: de1220, population: 20, ftol: 0, xtol: 0}", 20, 1e-16, 1e-12,
     1e-3},
    {"pso_gen", "pagmo", "{algorithm: pso_gen, population: 20}", 20, 1e-10, 1e-2, 1e-12},
};

class OptimizerTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    if (!has_plugin(GetParam().plugin)) {
      GTEST_SKIP() << "the '" << GetParam().plugin << "' plugin was not built (pagmo2 missing?)";
    }
  }
  RunResult run(const SearchBox& box, std::uint64_t seed, std::size_t budget, const Cost& cost) {
    return drive(GetParam().plugin, GetParam().settings, box, seed, budget, cost);
  }
};

TEST_P(OptimizerTest, SameSeedSameRunDifferentSeedDifferentRun) {
  const RunResult a = run(cube(6, -5, 5), 42, 600, sphere);
  const RunResult b = run(cube(6, -5, 5), 42, 600, sphere);
  const RunResult c = run(cube(6, -5, 5), 43, 600, sphere);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    ASSERT_EQ(0, std::memcmp(a.history[i].data(), b.history[i].data(),
                             a.history[i].size() * sizeof(double)))
        << "candidate " << i;
  }
  ASSERT_EQ(a.best.size(), b.best.size());
  EXPECT_EQ(0, std::memcmp(a.best.data(), b.best.data(), a.best.size() * sizeof(double)));
  EXPECT_EQ(std::memcmp(&a.best_cost, &b.best_cost, sizeof(double)), 0);
  EXPECT_NE(a.history, c.history);
}

TEST_P(OptimizerTest, SpendsTheBudgetExactly) {
  for (std::size_t budget : {1u, 7u, 47u, 133u}) {
    const RunResult r = run(cube(3, -1, 1), 5, budget, sphere);
    EXPECT_EQ(r.evaluations, budget) << "budget " << budget;
    EXPECT_EQ(r.history.size(), budget);
  }
}

TEST_P(OptimizerTest, OneAskPerGeneration) {
  // Every batch but a budget-cut last one is a whole generation, pagmo's replay included.
  const RunResult r = run(cube(4, -5, 5), 9, 1000, sphere);
  const std::size_t population = GetParam().population == 0 ? 15 * 4 : GetParam().population;
  for (std::size_t i = 1; i + 1 < r.batch_sizes.size(); ++i) {
    EXPECT_EQ(r.batch_sizes[i], population) << "batch " << i;
  }
}

TEST_P(OptimizerTest, Converges) {
  const Case& c = GetParam();
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    const RunResult s = run(cube(6, -5, 5), seed, c.plugin == "pso" ? 4530 : 6000, sphere);
    EXPECT_LT(s.best_cost, c.sphere) << "sphere, seed " << seed;
    EXPECT_DOUBLE_EQ(sphere(s.best), s.best_cost);
    const RunResult r = run(cube(2, -2, 2), seed, 3000, rosenbrock);
    EXPECT_LT(r.best_cost, c.rosenbrock) << "Rosenbrock, seed " << seed;
    const RunResult o = run(cube(4, -1, 1), seed, 3000, outside_sphere);
    EXPECT_LT(o.best_cost - 16.0, c.bound) << "bound, seed " << seed;
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_NEAR(o.best[i], i % 2 == 0 ? 1.0 : -1.0, 1e-3) << "bound, seed " << seed;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Plugins, OptimizerTest, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return param_info.param.label;
                         });

struct BadSetting {
  std::string plugin;
  std::string yaml;
  std::string message;
};

std::ostream& operator<<(std::ostream& out, const BadSetting& b) {
  return out << b.plugin << " " << b.yaml;
}

class BadSettingTest : public ::testing::TestWithParam<BadSetting> {};

// With no attraction (cognitive = social = 0) and inertia 1 a particle coasts at its initial
// velocity, so the first swarm moves show where the velocities were drawn.
std::vector<double> first_swarm_moves(const std::string& velocity_setting) {
  PluginLoader loader;
  const ConfigNode settings = ConfigNode::parse(
      "{random_candidates: 4, particles: 4, iterations: 2, inertia: 1.0, cognitive: 0, social: 0, "
      "initial_range: [-0.1, 0.1]" +
          velocity_setting + "}",
      "test.yaml");
  auto optimizer = loader.create_optimizer("pso", OptimizerArgs{settings});
  optimizer->start(cube(3, -10, 10), 7, 100);
  const std::vector<Candidate> seeds = optimizer->ask();
  optimizer->tell(seeds, std::vector<double>(seeds.size(), 1.0));
  const std::vector<Candidate> moved = optimizer->ask();
  std::vector<double> moves;
  for (std::size_t p = 0; p < moved.size(); ++p)
    for (std::size_t i = 0; i < 3; ++i)
      moves.push_back(moved[p][i] - seeds[p][i]);
  return moves;
}

TEST(ParticleSwarm, InitialVelocitiesSpanTwiceTheInitialRangeByDefault) {
  const std::vector<double> moves = first_swarm_moves("");
  ASSERT_EQ(moves.size(), 12u);
  double largest = 0.0;
  for (double m : moves) {
    EXPECT_LE(std::abs(m), 0.2 + 1e-15);
    largest = std::max(largest, std::abs(m));
  }
  // 12 uniform draws in [-0.2, 0.2] all below 0.1 in size has probability 2^-12; the seed is
  // fixed, so this is a literal check that the range is not [-0.1, 0.1] or zero.
  EXPECT_GT(largest, 0.1);
}

TEST(ParticleSwarm, InitialVelocityIsTheSetting) {
  for (double m : first_swarm_moves(", initial_velocity: [0.5, 0.5]"))
    EXPECT_DOUBLE_EQ(m, 0.5);
  for (double m : first_swarm_moves(", initial_velocity: [0, 0]"))
    EXPECT_EQ(m, 0.0);
}

TEST_P(BadSettingTest, IsRefusedNamingTheKey) {
  const BadSetting& bad = GetParam();
  if (!has_plugin(bad.plugin))
    GTEST_SKIP() << "the '" << bad.plugin << "' plugin was not built";
  PluginLoader loader;
  const ConfigNode settings = ConfigNode::parse(bad.yaml, "test.yaml");
  try {
    loader.create_optimizer(bad.plugin, OptimizerArgs{settings});
    ADD_FAILURE() << "accepted " << bad.yaml;
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("test.yaml:1:"));
    EXPECT_THAT(e.what(), HasSubstr(bad.message));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Table, BadSettingTest,
    ::testing::Values(
        BadSetting{"pso", "{particles: 0}", "particles: expected a positive count, found '0'"},
        BadSetting{"pso", "{random_candidates: -3}", "random_candidates: expected a non-negative"},
        BadSetting{"pso", "{iterations: 0}", "iterations: expected a positive count"},
        BadSetting{"pso", "{inertia: 1.6}", "inertia: expected a number in [0, 1.5]"},
        BadSetting{"pso", "{cognitive: -0.5}", "cognitive: expected a non-negative number"},
        BadSetting{"pso", "{social: -1}", "social: expected a non-negative number"},
        BadSetting{"pso", "{initial_range: [0.1, -0.1]}", "initial_range: expected lo < hi"},
        BadSetting{"pso", "{initial_range: [1]}", "initial_range: expected a pair [lo, hi]"},
        BadSetting{"pso", "{initial_velocity: [0.2, -0.2]}", "initial_velocity: expected lo <= hi"},
        BadSetting{"pso", "{initial_velocity: 0.2}", "initial_velocity: expected a pair [lo, hi]"},
        BadSetting{"pso", "{max_velocity: 0}", "max_velocity: expected a positive fraction"},
        BadSetting{"pso", "{particle: 10}", "unknown key 'particle'"},
        BadSetting{"de", "{popsize: 0}", "popsize: expected a positive count"},
        BadSetting{"de", "{maxiter: 0}", "maxiter: expected a positive count"},
        BadSetting{"de", "{mutation: [1.0, 0.5]}", "mutation: expected a number in [0, 2)"},
        BadSetting{"de", "{mutation: 2}", "mutation: expected a number in [0, 2)"},
        BadSetting{"de", "{recombination: 1.5}", "recombination: expected a probability"},
        BadSetting{"de", "{init: sobol}", "init: expected one of latinhypercube, random"},
        BadSetting{"de", "{tol: -0.1}", "tol: expected a non-negative tolerance"},
        BadSetting{"de", "{strategy: best1bin}", "unknown key 'strategy'"},
        BadSetting{"pagmo", "{population: 20}", "missing key 'algorithm'"},
        BadSetting{"pagmo", "{algorithm: cmaez}", "algorithm: expected one of cmaes"},
        BadSetting{"pagmo", "{algorithm: cmaes, population: 4}",
                   "population: expected at least 5 individuals for cmaes"},
        BadSetting{"pagmo", "{algorithm: sade, population: 6}", "population: expected at least 7"},
        BadSetting{"pagmo", "{algorithm: cmaes, gen: 0}", "gen: expected a positive number"},
        BadSetting{"pagmo", "{algorithm: cmaes, cc: 2}", "cc: expected a number in [0, 1]"},
        BadSetting{"pagmo", "{algorithm: cmaes, sigma0: 0}", "sigma0: expected a positive"},
        BadSetting{"pagmo", "{algorithm: cmaes, ftol: -1}", "ftol: expected a non-negative"},
        BadSetting{"pagmo", "{algorithm: sade, sigma0: 0.3}", "unknown key 'sigma0'"},
        BadSetting{"pagmo", "{algorithm: xnes, sigma0: 1.5}",
                   "sigma0: expected a number in (0, 1]"},
        BadSetting{"pagmo", "{algorithm: sade, variant: 19}",
                   "variant: expected an integer in 1..18"},
        BadSetting{"pagmo", "{algorithm: de1220, allowed_variants: [2, 0]}",
                   "allowed_variants[1]: expected a variant in 1..18"},
        BadSetting{"pagmo", "{algorithm: de1220, variant_adptv: 3}", "variant_adptv: expected an"},
        BadSetting{"pagmo", "{algorithm: pso_gen, eta1: 4.5}", "eta1: expected a number in [0, 4]"},
        BadSetting{"pagmo", "{algorithm: pso_gen, max_vel: 0}", "max_vel: expected a fraction"},
        BadSetting{"pagmo", "{algorithm: pso_gen, population: 5, neighb_param: 10}",
                   "neighb_param: expected, for the ring topology"}));

}  // namespace
}  // namespace gs
