// The paper's hybrid optimiser: a random search whose fittest candidates seed a particle swarm.
//
//   1. `random_candidates` candidates, each coordinate uniform in `initial_range` (clipped into the
//      box), are asked for in one batch.
//   2. The fittest `particles` of them become the swarm: positions and personal bests. When there
//      are fewer random candidates than particles, the rest start at unevaluated random points of
//      the same range, with no personal best until their first evaluation.
//   3. `iterations` times: every particle moves by
//        v = w v + c1 r1 (pbest - x) + c2 r2 (gbest - x),   x = clamp(x + v, box)
//      with r1, r2 drawn per coordinate, uniform in [0, 1); then the whole swarm is asked for.
//
// Initial velocities are drawn per coordinate, uniform in `initial_velocity`. The default is the
// reference's (its PSO, torch_pso, draws them in +-(hi - lo) of the initial range): with inertia
// 0.6 a particle coasts about 2.5 times its first velocity, so the swarm explores well beyond the
// range the random candidates came from. A swarm started at rest (`initial_velocity: [0, 0]`) only
// contracts towards its bests: on the paper's CIRL training it ends with weights half the size of
// the authors' and a best training cost of 6.2 to 7.7 against 4.9 (docs/results.md).
//
// Positions leaving the box are clamped onto it; the velocity is left as computed, so the inertia
// term decays it instead of the particle bouncing. gbest is the best evaluated point of the whole
// run, random phase included. NaN costs (failed evaluations) are worse than any number.
//
// The evaluation budget of start() caps the run: ask() returns a shorter batch (the first
// particles) when the budget is nearly spent, and finished() is true once either the budget or
// the iterations are used up.
//
// settings (defaults are the paper's):
//   random_candidates: 30        particles: 30          iterations: 150
//   inertia: 0.6 (in [0, 1.5])   cognitive: 1.0 (>= 0)  social: 1.0 (>= 0)
//   initial_range: [-0.1, 0.1]   per coordinate, lo < hi
//   initial_velocity: [-(hi - lo), hi - lo] of initial_range; per coordinate, lo <= hi
//   max_velocity: absent = no limit; else |v_i| <= max_velocity * (upper_i - lower_i), > 0
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <tuple>
#include <utility>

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

// NaN compares false both ways, which would freeze a NaN personal best forever.
double rank_value(double cost) {
  return std::isnan(cost) ? kInf : cost;
}

// A setting [lo, hi], its order left to the caller.
std::pair<double, double> read_pair(const ConfigNode& node) {
  if (!node.is_sequence() || node.size() != 2)
    node.fail_expected("a pair [lo, hi]");
  return {node.at(std::size_t{0}).as_double(), node.at(std::size_t{1}).as_double()};
}

class ParticleSwarm final : public Optimizer {
 public:
  explicit ParticleSwarm(const OptimizerArgs& args) {
    const ConfigNode& s = args.settings;
    s.allow_only({"random_candidates", "particles", "iterations", "inertia", "cognitive", "social",
                  "initial_range", "initial_velocity", "max_velocity"});
    random_candidates_ =
        count_setting(s, "random_candidates", random_candidates_, limits::optimizer_population,
                      "limits::optimizer_population");
    particles_ = count_setting(s, "particles", particles_, limits::optimizer_population,
                               "limits::optimizer_population");
    iterations_ = count_setting(s, "iterations", iterations_, limits::optimizer_iterations,
                                "limits::optimizer_iterations");
    inertia_ = number_setting(s, "inertia", inertia_, 0.0, 1.5, "a number in [0, 1.5]");
    cognitive_ = number_setting(s, "cognitive", cognitive_, 0.0, kInf, "a non-negative number");
    social_ = number_setting(s, "social", social_, 0.0, kInf, "a non-negative number");
    if (auto range = s.find("initial_range")) {
      std::tie(range_low_, range_high_) = read_pair(*range);
      if (!(range_low_ < range_high_)) {
        range->fail(fmt::format("expected lo < hi, found [{}, {}]", range_low_, range_high_));
      }
    }
    velocity_low_ = -(range_high_ - range_low_);
    velocity_high_ = range_high_ - range_low_;
    if (auto velocity = s.find("initial_velocity")) {
      std::tie(velocity_low_, velocity_high_) = read_pair(*velocity);
      if (!(velocity_low_ <= velocity_high_)) {
        velocity->fail(
            fmt::format("expected lo <= hi, found [{}, {}]", velocity_low_, velocity_high_));
      }
    }
    if (s.has("max_velocity")) {
      max_velocity_ =
          positive_setting(s, "max_velocity", 0.0, kInf, "a positive fraction of the box width");
    }
  }

  void start(const SearchBox& box, std::uint64_t seed, std::size_t evaluation_budget) override {
    check_search_box(box, "pso");
    search_.begin(box, seed, evaluation_budget);
    const std::size_t n = box.dimension();
    search_.iteration = 0;
    search_.in_swarm_phase = false;
    search_.asked = 0;
    search_.draw_low.resize(n);
    search_.draw_high.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      search_.draw_low[i] = std::clamp(range_low_, box.lower[i], box.upper[i]);
      search_.draw_high[i] = std::clamp(range_high_, box.lower[i], box.upper[i]);
    }
    if (max_velocity_) {
      search_.velocity_limit.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        search_.velocity_limit[i] = *max_velocity_ * (box.upper[i] - box.lower[i]);
      }
    }
    search_.swarm.clear();
    search_.random_batch.clear();
  }

  bool finished() const override {
    return search_.progress.evaluations >= search_.progress.budget ||
           (search_.in_swarm_phase && search_.iteration >= iterations_);
  }

  std::vector<Candidate> ask() override {
    check_ask("pso", !search_.box.lower.empty(), search_.asked);
    if (finished())
      return {};
    const std::size_t left = search_.progress.budget - search_.progress.evaluations;
    if (!search_.in_swarm_phase) {
      search_.random_batch.assign(std::min(random_candidates_, left), Candidate());
      for (auto& candidate : search_.random_batch)
        candidate = random_point();
      // A warm start replaces the first random candidates, after the draw, so the others stay
      // as without it; the swarm is seeded from this batch.
      put_starting_points(search_.box, search_.random_batch);
      search_.asked = search_.random_batch.size();
      return search_.random_batch;
    }
    search_.asked = std::min(particles_, left);
    std::vector<Candidate> batch;
    batch.reserve(search_.asked);
    for (std::size_t p = 0; p < search_.asked; ++p) {
      move(search_.swarm[p]);
      batch.push_back(search_.swarm[p].x);
    }
    return batch;
  }

  void tell(std::span<const Candidate> candidates, std::span<const double> costs) override {
    check_tell("pso", candidates.size(), costs.size(), search_.asked);
    for (std::size_t i = 0; i < costs.size(); ++i) {
      if (rank_value(costs[i]) < search_.progress.best_cost) {
        search_.progress.best_cost = rank_value(costs[i]);
        search_.best = candidates[i];
      }
    }
    search_.progress.evaluations += costs.size();
    search_.asked = 0;
    if (!search_.in_swarm_phase) {
      seed_swarm(costs);
      return;
    }
    for (std::size_t p = 0; p < costs.size(); ++p) {
      Particle& particle = search_.swarm[p];
      if (rank_value(costs[p]) < particle.best_cost) {
        particle.best_cost = rank_value(costs[p]);
        particle.best_x = particle.x;
      }
    }
    ++search_.iteration;
  }

  const Candidate& best_candidate() const override { return search_.best; }
  double best_cost() const override { return search_.progress.best_cost; }
  std::size_t evaluations() const override { return search_.progress.evaluations; }

  nlohmann::json save_state() const override {
    nlohmann::json swarm = nlohmann::json::array();
    for (const Particle& p : search_.swarm) {
      swarm.push_back({{"x", exact_json(std::span<const double>(p.x))},
                       {"v", exact_json(std::span<const double>(p.v))},
                       {"best_x", exact_json(std::span<const double>(p.best_x))},
                       {"best_cost", exact_json(p.best_cost)}});
    }
    nlohmann::json state = saved_state_header("pso", 2, settings_json(), search_.box);
    state.update({{"draw_low", exact_json(std::span<const double>(search_.draw_low))},
                  {"draw_high", exact_json(std::span<const double>(search_.draw_high))},
                  {"velocity_limit", exact_json(std::span<const double>(search_.velocity_limit))},
                  {"iteration", search_.iteration},
                  {"in_swarm_phase", search_.in_swarm_phase},
                  {"asked", search_.asked},
                  {"random_batch", exact_json(search_.random_batch)},
                  {"swarm", std::move(swarm)},
                  {"best", exact_json(std::span<const double>(search_.best))},
                  {"random", random_state_json(search_.random)}});
    state.update(saved_progress_json(search_.progress));
    return state;
  }

  void load_state(const nlohmann::json& state) override {
    load_saved_state("pso", [&] {
      check_saved_state_header(state, "pso", 2, settings_json());
      Search loaded;
      loaded.box = saved_search_box(state, "pso");
      const std::size_t n = loaded.box.dimension();
      loaded.draw_low = exact_doubles(state.at("draw_low"), "pso draw_low");
      loaded.draw_high = exact_doubles(state.at("draw_high"), "pso draw_high");
      loaded.velocity_limit = exact_doubles(state.at("velocity_limit"), "pso velocity_limit");
      loaded.random_batch = exact_candidates(state.at("random_batch"), "pso random_batch");
      for (const auto& p : state.at("swarm")) {
        loaded.swarm.push_back(Particle{exact_doubles(p.at("x"), "pso particle x"),
                                        exact_doubles(p.at("v"), "pso particle v"),
                                        exact_doubles(p.at("best_x"), "pso particle best_x"),
                                        exact_double(p.at("best_cost"), "pso particle best_cost")});
      }
      loaded.best = exact_doubles(state.at("best"), "pso best");
      loaded.in_swarm_phase = state.at("in_swarm_phase").get<bool>();
      loaded.asked = state.at("asked").get<std::size_t>();
      const bool swarming = loaded.in_swarm_phase;
      bool fits = loaded.draw_low.size() == n && loaded.draw_high.size() == n &&
                  loaded.best.size() == n &&
                  loaded.velocity_limit.size() == (max_velocity_ ? n : 0) &&
                  loaded.swarm.size() == (swarming ? particles_ : 0) &&
                  loaded.asked <= (swarming ? particles_ : loaded.random_batch.size());
      for (const auto& c : loaded.random_batch)
        fits = fits && c.size() == n;
      for (const auto& p : loaded.swarm) {
        fits = fits && p.x.size() == n && p.v.size() == n && p.best_x.size() == n;
      }
      if (!fits)
        throw Error("pso: the saved state's sizes do not fit together or the settings");
      loaded.random = saved_random(state);
      loaded.progress = saved_progress(state, "pso");
      loaded.iteration = state.at("iteration").get<std::size_t>();
      search_ = std::move(loaded);
    });
  }

 private:
  struct Particle {
    Candidate x;
    std::vector<double> v;
    Candidate best_x;
    double best_cost = kInf;
  };

  nlohmann::json settings_json() const {
    return {
        {"random_candidates", random_candidates_},
        {"particles", particles_},
        {"iterations", iterations_},
        {"inertia", exact_json(inertia_)},
        {"cognitive", exact_json(cognitive_)},
        {"social", exact_json(social_)},
        {"initial_range", nlohmann::json::array({exact_json(range_low_), exact_json(range_high_)})},
        {"initial_velocity",
         nlohmann::json::array({exact_json(velocity_low_), exact_json(velocity_high_)})},
        {"max_velocity", max_velocity_ ? exact_json(*max_velocity_) : nlohmann::json()}};
  }

  Candidate random_point() {
    Candidate x(search_.box.dimension());
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] = search_.random.uniform(search_.draw_low[i], search_.draw_high[i]);
    return x;
  }

  void seed_swarm(std::span<const double> costs) {
    std::vector<std::size_t> order(costs.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    // Stable, so ties keep the order they were drawn in and the run stays reproducible.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return rank_value(costs[a]) < rank_value(costs[b]);
    });
    search_.swarm.assign(particles_, Particle());
    for (std::size_t p = 0; p < particles_; ++p) {
      Particle& particle = search_.swarm[p];
      if (p < order.size()) {
        particle.x = search_.random_batch[order[p]];
        particle.best_x = particle.x;
        particle.best_cost = rank_value(costs[order[p]]);
      } else {
        particle.x = random_point();
        particle.best_x = particle.x;  // attracts nothing: pbest - x is zero until evaluated
      }
      particle.v.resize(search_.box.dimension());
      for (double& v : particle.v)
        v = search_.random.uniform(velocity_low_, velocity_high_);
    }
    search_.random_batch.clear();
    search_.in_swarm_phase = true;
  }

  void move(Particle& particle) {
    for (std::size_t i = 0; i < particle.x.size(); ++i) {
      const double r1 = search_.random.uniform();
      const double r2 = search_.random.uniform();
      double v = inertia_ * particle.v[i] + cognitive_ * r1 * (particle.best_x[i] - particle.x[i]) +
                 social_ * r2 * (search_.best[i] - particle.x[i]);
      if (max_velocity_)
        v = std::clamp(v, -search_.velocity_limit[i], search_.velocity_limit[i]);
      particle.v[i] = v;
      particle.x[i] = std::clamp(particle.x[i] + v, search_.box.lower[i], search_.box.upper[i]);
    }
  }

  std::size_t random_candidates_ = 30;
  std::size_t particles_ = 30;
  std::size_t iterations_ = 150;
  double inertia_ = 0.6;
  double cognitive_ = 1.0;
  double social_ = 1.0;
  double range_low_ = -0.1;
  double range_high_ = 0.1;
  double velocity_low_ = -0.2;
  double velocity_high_ = 0.2;
  std::optional<double> max_velocity_;

  // What a run has done so far: start() sets it, save_state() writes it, load_state() reads a
  // whole new one before it replaces this, so a bad state leaves the optimizer as it was.
  struct Search : SearchRun {
    std::vector<double> draw_low, draw_high, velocity_limit;
    std::size_t iteration = 0;
    bool in_swarm_phase = false;
    std::size_t asked = 0;
    std::vector<Candidate> random_batch;
    std::vector<Particle> swarm;
  };
  Search search_;
};

}  // namespace
}  // namespace gs::optimizers

GAINSCHED_EXPORT_OPTIMIZER(gs::optimizers::ParticleSwarm, "pso", "1.0.0",
                           "the paper's hybrid: random candidates seed a particle swarm")
