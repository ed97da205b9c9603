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
// Initial velocities are zero. The seeds were chosen because they are good; a random initial
// velocity would throw them out of the region the random search found before the swarm had learnt
// anything, and the paper's update needs no velocity to start: the first move is pure attraction
// towards the personal and global bests. The price is that the global best particle stands still
// (and is evaluated again at the same point) until someone beats it.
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
//   max_velocity: absent = no limit; else |v_i| <= max_velocity * (upper_i - lower_i), > 0
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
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

std::size_t positive_count(const ConfigNode& settings, std::string_view key, std::size_t fallback) {
  auto node = settings.find(key);
  if (!node)
    return fallback;
  const std::size_t value = node->as_size();
  if (value == 0)
    node->fail_expected("a positive count");
  return value;
}

double number_in(const ConfigNode& settings, std::string_view key, double fallback, double low,
                 double high, const char* what) {
  auto node = settings.find(key);
  if (!node)
    return fallback;
  const double value = node->as_double();
  if (!(value >= low && value <= high))
    node->fail_expected(what);
  return value;
}

class ParticleSwarm final : public Optimizer {
 public:
  explicit ParticleSwarm(const OptimizerArgs& args) : random_(0) {
    const ConfigNode& s = args.settings;
    s.allow_only({"random_candidates", "particles", "iterations", "inertia", "cognitive", "social",
                  "initial_range", "max_velocity"});
    random_candidates_ = positive_count(s, "random_candidates", random_candidates_);
    particles_ = positive_count(s, "particles", particles_);
    iterations_ = positive_count(s, "iterations", iterations_);
    inertia_ = number_in(s, "inertia", inertia_, 0.0, 1.5, "a number in [0, 1.5]");
    cognitive_ = number_in(s, "cognitive", cognitive_, 0.0, kInf, "a non-negative number");
    social_ = number_in(s, "social", social_, 0.0, kInf, "a non-negative number");
    if (auto range = s.find("initial_range")) {
      if (!range->is_sequence() || range->size() != 2)
        range->fail_expected("a pair [lo, hi]");
      range_low_ = range->at(std::size_t{0}).as_double();
      range_high_ = range->at(std::size_t{1}).as_double();
      if (!(range_low_ < range_high_)) {
        range->fail(fmt::format("expected lo < hi, found [{}, {}]", range_low_, range_high_));
      }
    }
    if (auto velocity = s.find("max_velocity")) {
      max_velocity_ = velocity->as_double();
      if (!(*max_velocity_ > 0.0)) {
        velocity->fail_expected("a positive fraction of the box width");
      }
    }
  }

  void start(const SearchBox& box, std::uint64_t seed, std::size_t evaluation_budget) override {
    check_box(box);
    box_ = box;
    const std::size_t n = box.dimension();
    random_.reseed(seed);
    budget_ = evaluation_budget;
    evaluations_ = 0;
    iteration_ = 0;
    in_swarm_phase_ = false;
    asked_ = 0;
    best_cost_ = kInf;
    best_.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      best_[i] = 0.5 * (box.lower[i] + box.upper[i]);
    draw_low_.resize(n);
    draw_high_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      draw_low_[i] = std::clamp(range_low_, box.lower[i], box.upper[i]);
      draw_high_[i] = std::clamp(range_high_, box.lower[i], box.upper[i]);
    }
    if (max_velocity_) {
      velocity_limit_.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        velocity_limit_[i] = *max_velocity_ * (box.upper[i] - box.lower[i]);
      }
    }
    swarm_.clear();
    random_batch_.clear();
  }

  bool finished() const override {
    return evaluations_ >= budget_ || (in_swarm_phase_ && iteration_ >= iterations_);
  }

  std::vector<Candidate> ask() override {
    if (box_.lower.empty())
      throw Error("pso: ask() before start()");
    if (asked_ != 0)
      throw Error("pso: ask() twice without tell() in between");
    if (finished())
      return {};
    const std::size_t left = budget_ - evaluations_;
    if (!in_swarm_phase_) {
      random_batch_.assign(std::min(random_candidates_, left), Candidate());
      for (auto& candidate : random_batch_)
        candidate = random_point();
      asked_ = random_batch_.size();
      return random_batch_;
    }
    asked_ = std::min(particles_, left);
    std::vector<Candidate> batch;
    batch.reserve(asked_);
    for (std::size_t p = 0; p < asked_; ++p) {
      move(swarm_[p]);
      batch.push_back(swarm_[p].x);
    }
    return batch;
  }

  void tell(std::span<const Candidate> candidates, std::span<const double> costs) override {
    if (candidates.size() != costs.size() || costs.size() != asked_) {
      throw Error(fmt::format("pso: told {} costs for {} candidates, the last ask() returned {}",
                              costs.size(), candidates.size(), asked_));
    }
    for (std::size_t i = 0; i < costs.size(); ++i) {
      if (rank_value(costs[i]) < best_cost_) {
        best_cost_ = rank_value(costs[i]);
        best_ = candidates[i];
      }
    }
    evaluations_ += costs.size();
    asked_ = 0;
    if (!in_swarm_phase_) {
      seed_swarm(costs);
      return;
    }
    for (std::size_t p = 0; p < costs.size(); ++p) {
      Particle& particle = swarm_[p];
      if (rank_value(costs[p]) < particle.best_cost) {
        particle.best_cost = rank_value(costs[p]);
        particle.best_x = particle.x;
      }
    }
    ++iteration_;
  }

  const Candidate& best_candidate() const override { return best_; }
  double best_cost() const override { return best_cost_; }
  std::size_t evaluations() const override { return evaluations_; }

 private:
  struct Particle {
    Candidate x;
    std::vector<double> v;
    Candidate best_x;
    double best_cost = kInf;
  };

  static void check_box(const SearchBox& box) {
    if (box.lower.size() != box.upper.size() || box.lower.empty()) {
      throw Error("pso: the box needs as many lower as upper bounds, at least one");
    }
    for (std::size_t i = 0; i < box.lower.size(); ++i) {
      if (!(box.lower[i] <= box.upper[i]) || !std::isfinite(box.lower[i]) ||
          !std::isfinite(box.upper[i])) {
        throw Error(fmt::format("pso: bound {} is [{}, {}], expected finite lower <= upper", i,
                                box.lower[i], box.upper[i]));
      }
    }
  }

  Candidate random_point() {
    Candidate x(box_.dimension());
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] = random_.uniform(draw_low_[i], draw_high_[i]);
    return x;
  }

  void seed_swarm(std::span<const double> costs) {
    std::vector<std::size_t> order(costs.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    // Stable, so ties keep the order they were drawn in and the run stays reproducible.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return rank_value(costs[a]) < rank_value(costs[b]);
    });
    swarm_.assign(particles_, Particle());
    for (std::size_t p = 0; p < particles_; ++p) {
      Particle& particle = swarm_[p];
      if (p < order.size()) {
        particle.x = random_batch_[order[p]];
        particle.best_x = particle.x;
        particle.best_cost = rank_value(costs[order[p]]);
      } else {
        particle.x = random_point();
        particle.best_x = particle.x;  // attracts nothing: pbest - x is zero until evaluated
      }
      particle.v.assign(box_.dimension(), 0.0);
    }
    random_batch_.clear();
    in_swarm_phase_ = true;
  }

  void move(Particle& particle) {
    for (std::size_t i = 0; i < particle.x.size(); ++i) {
      const double r1 = random_.uniform();
      const double r2 = random_.uniform();
      double v = inertia_ * particle.v[i] + cognitive_ * r1 * (particle.best_x[i] - particle.x[i]) +
                 social_ * r2 * (best_[i] - particle.x[i]);
      if (max_velocity_)
        v = std::clamp(v, -velocity_limit_[i], velocity_limit_[i]);
      particle.v[i] = v;
      particle.x[i] = std::clamp(particle.x[i] + v, box_.lower[i], box_.upper[i]);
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
  std::optional<double> max_velocity_;

  SearchBox box_;
  Random random_;
  std::vector<double> draw_low_, draw_high_, velocity_limit_;
  std::size_t budget_ = 0;
  std::size_t evaluations_ = 0;
  std::size_t iteration_ = 0;
  bool in_swarm_phase_ = false;
  std::size_t asked_ = 0;
  std::vector<Candidate> random_batch_;
  std::vector<Particle> swarm_;
  Candidate best_;
  double best_cost_ = kInf;
};

}  // namespace
}  // namespace gs::optimizers

GAINSCHED_EXPORT_OPTIMIZER(gs::optimizers::ParticleSwarm, "pso", "1.0.0",
                           "the paper's hybrid: random candidates seed a particle swarm")
