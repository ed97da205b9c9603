// Differential evolution, as SciPy's differential_evolution runs it by default, so a result of the
// reference's static-PID tuning can be reproduced in kind:
//
//   strategy best1bin   trial = best + F (x_r0 - x_r1), binomial crossover with the target,
//                       r0 != r1 != target, one coordinate always taken from the mutant
//   population          max(5, popsize * dimension) members (SciPy's rule)
//   mutation F          dithered: drawn uniformly in [lo, hi) once per generation
//   selection           greedy: a trial replaces its target when its cost is lower or equal
//   convergence         after a generation, stop when std(costs) <= tol * |mean(costs)|
//
// Where it departs from SciPy, and why:
//   - One generation is one ask(): trials are built from the population as it was at the start of
//     the generation. That is SciPy's updating='deferred' (what it uses with workers), not its
//     default 'immediate', which needs each cost before building the next trial and would make
//     batches of one.
//   - A trial coordinate outside the box is clipped onto the bound. SciPy resamples it uniformly
//     in the bounds instead; clipping keeps an optimum sitting on a bound reachable in one step,
//     which is where saturated gains tend to end up.
//   - No final polishing with L-BFGS-B (SciPy's polish=True): it needs its own cost evaluations
//     outside the budget and is the engine's decision, not the optimiser's.
//   - The random numbers come from gs::Random, so runs match across platforms but not SciPy's.
// NaN costs (failed evaluations) are worse than any number. The budget of start() caps the run:
// the last batch is cut short (the first members' trials) when the budget is nearly spent.
//
// settings:
//   popsize: 15               population = max(5, popsize * dimension)
//   mutation: [0.5, 1.0]      [lo, hi], 0 <= lo < hi < 2, for dithering; or a number in [0, 2)
//   recombination: 0.7        crossover probability, in [0, 1]
//   maxiter: 1000             generations after the initial population
//   init: latinhypercube      or random (uniform in the box)
//   tol: 0.01                 relative convergence tolerance, >= 0; 0 disables the test
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "gainsched/bounded_settings.hpp"
#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/plugin.hpp"
#include "gainsched/random.hpp"

namespace gs::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// NaN compares false both ways: a NaN member could never be replaced.
double rank_value(double cost) {
  return std::isnan(cost) ? kInf : cost;
}

// Uniform in {0, ..., n - 1}.
std::size_t below(Random& random, std::size_t n) {
  return std::min(n - 1, static_cast<std::size_t>(random.uniform() * static_cast<double>(n)));
}

class DifferentialEvolution final : public Optimizer {
 public:
  explicit DifferentialEvolution(const OptimizerArgs& args) {
    const ConfigNode& s = args.settings;
    s.allow_only({"popsize", "mutation", "recombination", "maxiter", "init", "tol"});
    popsize_ = count_setting(s, "popsize", popsize_, limits::optimizer_population,
                             "limits::optimizer_population");
    maxiter_ = count_setting(s, "maxiter", maxiter_, limits::optimizer_iterations,
                             "limits::optimizer_iterations");
    if (auto node = s.find("mutation")) {
      const char* what = "a number in [0, 2) or a pair [lo, hi] with 0 <= lo < hi < 2";
      if (node->is_sequence()) {
        if (node->size() != 2)
          node->fail_expected(what);
        mutation_low_ = node->at(std::size_t{0}).as_double();
        mutation_high_ = node->at(std::size_t{1}).as_double();
        if (!(mutation_low_ >= 0.0 && mutation_low_ < mutation_high_ && mutation_high_ < 2.0)) {
          node->fail(
              fmt::format("expected {}, found [{}, {}]", what, mutation_low_, mutation_high_));
        }
        dither_ = true;
      } else {
        mutation_low_ = mutation_high_ = node->as_double();
        if (!(mutation_low_ >= 0.0 && mutation_low_ < 2.0))
          node->fail_expected(what);
        dither_ = false;
      }
    }
    recombination_ =
        number_setting(s, "recombination", recombination_, 0.0, 1.0, "a probability in [0, 1]");
    if (auto node = s.find("init"))
      latin_hypercube_ = node->as_choice({"latinhypercube", "random"}) == "latinhypercube";
    tol_ = number_setting(s, "tol", tol_, 0.0, kInf, "a non-negative tolerance (0 disables it)");
  }

  void start(const SearchBox& box, std::uint64_t seed, std::size_t evaluation_budget) override {
    check_search_box(box, "de");
    search_.begin(box, seed, evaluation_budget);
    search_.generation = 0;
    search_.converged = false;
    search_.asked = 0;
    // popsize counts members per dimension, so the population is known only here.
    if (popsize_ > limits::optimizer_population / std::max<std::size_t>(1, box.dimension())) {
      throw ConfigError(
          fmt::format("de: popsize {} x {} parameters is more than the limit of {} members "
                      "(limits::optimizer_population)",
                      popsize_, box.dimension(), limits::optimizer_population));
    }
    search_.members = std::max<std::size_t>(5, popsize_ * box.dimension());
    search_.population = initial_population();
    // A warm start replaces the first members, after the draw, so the others stay as without it.
    put_starting_points(box, search_.population);
    search_.energies.assign(search_.members, kInf);
    search_.trials.clear();
  }

  bool finished() const override {
    return search_.progress.evaluations >= search_.progress.budget ||
           search_.generation > maxiter_ || search_.converged;
  }

  std::vector<Candidate> ask() override {
    check_ask("de", !search_.box.lower.empty(), search_.asked);
    if (finished())
      return {};
    search_.asked =
        std::min(search_.members, search_.progress.budget - search_.progress.evaluations);
    if (search_.generation == 0) {
      return std::vector<Candidate>(search_.population.begin(),
                                    search_.population.begin() + search_.asked);
    }
    const double scale =
        dither_ ? search_.random.uniform(mutation_low_, mutation_high_) : mutation_low_;
    const std::size_t best = best_member();
    const std::size_t n = search_.box.dimension();
    search_.trials.assign(search_.asked, Candidate(n));
    for (std::size_t target = 0; target < search_.asked; ++target) {
      // Two distinct members other than the target, drawn without replacement.
      std::size_t r0 = below(search_.random, search_.members - 1);
      if (r0 >= target)
        ++r0;
      std::size_t r1 = below(search_.random, search_.members - 2);
      const std::size_t skip_low = std::min(target, r0), skip_high = std::max(target, r0);
      if (r1 >= skip_low)
        ++r1;
      if (r1 >= skip_high)
        ++r1;
      const std::size_t fill_point = below(search_.random, n);
      Candidate& trial = search_.trials[target];
      for (std::size_t j = 0; j < n; ++j) {
        const bool cross = search_.random.uniform() < recombination_ || j == fill_point;
        const double mutant = search_.population[best][j] +
                              scale * (search_.population[r0][j] - search_.population[r1][j]);
        trial[j] = std::clamp(cross ? mutant : search_.population[target][j], search_.box.lower[j],
                              search_.box.upper[j]);
      }
    }
    return search_.trials;
  }

  void tell(std::span<const Candidate> candidates, std::span<const double> costs) override {
    check_tell("de", candidates.size(), costs.size(), search_.asked);
    for (std::size_t i = 0; i < costs.size(); ++i) {
      const double cost = rank_value(costs[i]);
      if (cost < search_.progress.best_cost) {
        search_.progress.best_cost = cost;
        search_.best = candidates[i];
      }
      if (search_.generation == 0) {
        search_.energies[i] = cost;
      } else if (cost <= search_.energies[i]) {
        search_.energies[i] = cost;
        search_.population[i] = search_.trials[i];
      }
    }
    search_.progress.evaluations += costs.size();
    search_.asked = 0;
    if (search_.generation > 0 && tol_ > 0.0)
      search_.converged = population_converged();
    ++search_.generation;
  }

  const Candidate& best_candidate() const override { return search_.best; }
  double best_cost() const override { return search_.progress.best_cost; }
  std::size_t evaluations() const override { return search_.progress.evaluations; }

  nlohmann::json save_state() const override {
    nlohmann::json state = saved_state_header("de", 1, settings_json(), search_.box);
    state.update(saved_progress_json(search_.progress));
    state.update({{"generation", search_.generation},
                  {"converged", search_.converged},
                  {"members", search_.members},
                  {"asked", search_.asked},
                  {"population", exact_json(search_.population)},
                  {"energies", exact_json(std::span<const double>(search_.energies))},
                  {"trials", exact_json(search_.trials)},
                  {"best", exact_json(std::span<const double>(search_.best))},
                  {"random", random_state_json(search_.random)}});
    return state;
  }

  void load_state(const nlohmann::json& state) override {
    load_saved_state("de", [&] {
      check_saved_state_header(state, "de", 1, settings_json());
      Search loaded;
      loaded.box = saved_search_box(state, "de");
      const std::size_t n = loaded.box.dimension();
      loaded.members = state.at("members").get<std::size_t>();
      loaded.population = exact_candidates(state.at("population"), "de population");
      loaded.energies = exact_doubles(state.at("energies"), "de energies");
      loaded.trials = exact_candidates(state.at("trials"), "de trials");
      loaded.best = exact_doubles(state.at("best"), "de best");
      loaded.asked = state.at("asked").get<std::size_t>();
      const std::size_t members = loaded.members;
      bool fits = members == std::max<std::size_t>(5, popsize_ * n) &&
                  loaded.population.size() == members && loaded.energies.size() == members &&
                  loaded.trials.size() <= members && loaded.best.size() == n &&
                  loaded.asked <= members;
      for (const auto& c : loaded.population)
        fits = fits && c.size() == n;
      for (const auto& c : loaded.trials)
        fits = fits && c.size() == n;
      if (!fits)
        throw Error("de: the saved state's sizes do not fit together or the settings");
      loaded.random = saved_random(state);
      loaded.progress = saved_progress(state, "de");
      loaded.generation = state.at("generation").get<std::size_t>();
      loaded.converged = state.at("converged").get<bool>();
      search_ = std::move(loaded);
    });
  }

 private:
  nlohmann::json settings_json() const {
    return {{"popsize", popsize_},
            {"mutation",
             nlohmann::json::array({exact_json(mutation_low_), exact_json(mutation_high_)})},
            {"dither", dither_},
            {"recombination", exact_json(recombination_)},
            {"maxiter", maxiter_},
            {"init", latin_hypercube_ ? "latinhypercube" : "random"},
            {"tol", exact_json(tol_)}};
  }

  std::vector<Candidate> initial_population() {
    const std::size_t n = search_.box.dimension();
    std::vector<Candidate> population(search_.members, Candidate(n));
    if (latin_hypercube_) {
      // SciPy's scheme: one point in each of `search_.members` equal strata per coordinate, the
      // strata shuffled independently per coordinate.
      const double segment = 1.0 / static_cast<double>(search_.members);
      std::vector<double> samples(search_.members);
      for (std::size_t j = 0; j < n; ++j) {
        for (std::size_t k = 0; k < search_.members; ++k) {
          samples[k] = segment * search_.random.uniform() + segment * static_cast<double>(k);
        }
        for (std::size_t k = search_.members - 1; k > 0; --k)
          std::swap(samples[k], samples[below(search_.random, k + 1)]);
        for (std::size_t k = 0; k < search_.members; ++k) {
          population[k][j] =
              search_.box.lower[j] + samples[k] * (search_.box.upper[j] - search_.box.lower[j]);
        }
      }
    } else {
      for (auto& member : population) {
        for (std::size_t j = 0; j < n; ++j)
          member[j] = search_.random.uniform(search_.box.lower[j], search_.box.upper[j]);
      }
    }
    return population;
  }

  std::size_t best_member() const {
    return static_cast<std::size_t>(
        std::min_element(search_.energies.begin(), search_.energies.end()) -
        search_.energies.begin());
  }

  bool population_converged() const {
    double sum = 0.0;
    for (double e : search_.energies) {
      if (!std::isfinite(e))
        return false;
      sum += e;
    }
    const double mean = sum / static_cast<double>(search_.energies.size());
    double squares = 0.0;
    for (double e : search_.energies)
      squares += (e - mean) * (e - mean);
    return std::sqrt(squares / static_cast<double>(search_.energies.size())) <=
           tol_ * std::abs(mean);
  }

  std::size_t popsize_ = 15;
  double mutation_low_ = 0.5;
  double mutation_high_ = 1.0;
  bool dither_ = true;
  double recombination_ = 0.7;
  std::size_t maxiter_ = 1000;
  bool latin_hypercube_ = true;
  double tol_ = 0.01;

  // What a run has done so far: start() sets it, save_state() writes it, load_state() reads a
  // whole new one before it replaces this, so a bad state leaves the optimizer as it was.
  struct Search : SearchRun {
    std::size_t generation = 0;  // 0: the initial population is being evaluated
    bool converged = false;
    std::size_t members = 0;
    std::size_t asked = 0;
    std::vector<Candidate> population;
    std::vector<double> energies;
    std::vector<Candidate> trials;
  };
  Search search_;
};

}  // namespace
}  // namespace gs::optimizers

GAINSCHED_EXPORT_OPTIMIZER(gs::optimizers::DifferentialEvolution, "de", "1.0.0",
                           "differential evolution like SciPy's default (best1bin, dithered)")
