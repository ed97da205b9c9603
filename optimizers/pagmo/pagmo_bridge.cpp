// pagmo2 algorithms (cmaes, xnes, sade, pso_gen, de1220) behind the ask/tell interface.
//
// The mismatch: pagmo's evolve() calls the problem's fitness() itself, one decision vector at a
// time, while ask/tell wants a whole batch out before any cost comes back. Of the five algorithms
// only pso_gen can batch through a bfe, so bfe does not bridge them all; a helper thread parked
// inside fitness() would, but hands out one candidate per ask() (no parallel evaluation) and
// brings a thread into every run.
//
// The design here is "speculate, then replay", one generation at a time (gen = 1 per evolve):
//   - ask(): copy the algorithm (its RNG and adapted state: memory is always on) and the
//     population, and evolve the copy once with a problem whose fitness() looks the vector up in
//     the costs told so far for this generation. A vector not found is recorded as missing and
//     gets +inf. If anything was missing, the copy is thrown away and the missing vectors are the
//     batch.
//   - tell(): the costs go into the lookup table.
//   - the next ask() evolves a fresh copy of the same snapshot. Once a pass finds every cost it
//     asks for, that pass is exactly the generation pagmo would have run calling the real cost,
//     and it is kept (algorithm and population).
// In all five algorithms the vectors a generation evaluates are built before any of them is
// compared (CMA-ES and xNES sample the whole generation first; sade and de1220 mutate from the
// previous generation and its best; pso_gen moves every particle first), so one ask() returns the
// whole generation and the replay finds everything: no evaluation is wasted. Were an algorithm to
// depend on a cost within a generation, the replay would simply ask again for the vectors that
// changed. A pass that evaluates nothing means pagmo stopped on its ftol/xtol: the run is finished.
//
// One generation per evolve() with memory on is, for cmaes, xnes, sade and de1220, bit for bit the
// run a single long evolve() makes (checked against pagmo 2.18). Not for pso_gen: it restarts its
// positions from the population (the personal bests) at every call, which cripples it. So pso_gen
// is replayed from the start of the run instead: the snapshot is the initial population and an
// algorithm built for the whole run, the table keeps every cost told, and each pass is cut (an
// exception out of fitness()) at the end of the first generation with a miss. That costs pagmo's
// bookkeeping quadratically in the number of generations, negligible next to the evaluations.
//
// Determinism: the snapshot is replayed from the same state, so the same seed gives the same
// candidates. The initial population comes from gs::Random (uniform in the box) and is identical
// everywhere; pagmo's own draws use std::mt19937 through the standard distributions, so runs are
// reproducible on one standard library (libstdc++ here) but not bit-identical across them.
//
// Checkpoints: the state is not pagmo's objects but the run's inputs: the box, seed and budget,
// and every batch of costs told so far (with a digest of its candidates). load_state() starts a
// fresh bridge and replays the run, asking and telling those costs again; the bridge being
// deterministic, that rebuilds pagmo's algorithm, population and RNGs exactly as they were,
// without serialising them (their Boost.Serialization archives are neither stable across pagmo
// versions nor meant to cross a plugin boundary). The digests catch a replay that diverges (the
// state saved by another build of pagmo or of the standard library): load_state() refuses it.
// Replaying costs no cost evaluations, only pagmo's own work for the generations run so far.
//
// Candidates always lie in the box: force_bounds is on for cmaes and xnes (the others keep to the
// bounds themselves), and the bridge clips as a last resort. NaN costs reach pagmo as +inf.
//
// settings:
//   algorithm: cmaes | xnes | sade | pso_gen | de1220   (required)
//   population: 20          individuals per generation (cmaes >= 5, xnes >= 4, sade and de1220
//                           >= 7, pso_gen >= 2)
//   gen: absent = until the budget or pagmo's own stopping test; else the number of generations
//   and, passed to the pagmo constructor with pagmo's defaults:
//   cmaes:   cc, cs, c1, cmu (in [0, 1] or -1 = automatic), sigma0 (> 0, a fraction of the box
//            width), ftol, xtol (>= 0)
//   xnes:    eta_mu, eta_sigma, eta_b, sigma0 (in (0, 1] or -1 = automatic), ftol, xtol
//   sade:    variant (1..18), variant_adptv (1..2), ftol, xtol
//   de1220:  allowed_variants (a list of 1..18), variant_adptv (1..2), ftol, xtol
//   pso_gen: omega ([0, 1]), eta1, eta2 ([0, 4]), max_vel ((0, 1]), variant (1..6),
//            neighb_type (1..4), neighb_param (>= 1; for neighb_type 2, < 2 * population)
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <pagmo/algorithm.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/plugin.hpp"
#include "gainsched/random.hpp"
#include "pagmo_algorithm_settings.hpp"

namespace gs::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The exact bits, so -0.0 and 0.0 stay distinct keys as they are distinct vectors to pagmo.
using VectorKey = std::vector<std::uint64_t>;
VectorKey key_of(const pagmo::vector_double& x) {
  VectorKey key(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    key[i] = std::bit_cast<std::uint64_t>(x[i]);
  return key;
}

// FNV-1a over the bits of a batch: enough to tell a replayed batch from the one saved.
std::uint64_t digest_of(std::span<const Candidate> batch) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  const auto mix = [&](std::uint64_t word) {
    for (int byte = 0; byte < 8; ++byte) {
      hash ^= (word >> (8 * byte)) & 0xffU;
      hash *= 0x100000001b3ULL;
    }
  };
  mix(batch.size());
  for (const Candidate& x : batch) {
    mix(x.size());
    for (double v : x)
      mix(std::bit_cast<std::uint64_t>(v));
  }
  return hash;
}

// What the problem's fitness() consults; owned by the bridge, shared by every copy of the problem.
struct Oracle {
  std::map<VectorKey, double> told;  // costs told since the snapshot
  std::vector<pagmo::vector_double> missing;
  std::size_t calls = 0;
  std::size_t generation_size = 0;  // every algorithm here evaluates `population` per generation
  std::optional<std::size_t> first_miss;  // call index
  bool stop_after_missing_generation = false;
};

// Thrown out of fitness() to end a replay at the end of the first generation with a miss: what
// pagmo would do next depends on costs nobody knows yet. Not a std::exception on purpose.
struct StopPass {};

struct BridgeProblem {
  Oracle* oracle = nullptr;
  pagmo::vector_double lower, upper;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const std::size_t call = oracle->calls++;
    if (oracle->stop_after_missing_generation && oracle->first_miss &&
        call / oracle->generation_size > *oracle->first_miss / oracle->generation_size) {
      throw StopPass{};
    }
    const VectorKey key = key_of(x);
    if (auto it = oracle->told.find(key); it != oracle->told.end())
      return {it->second};
    if (!oracle->first_miss)
      oracle->first_miss = call;
    if (std::none_of(oracle->missing.begin(), oracle->missing.end(),
                     [&](const pagmo::vector_double& m) { return key_of(m) == key; })) {
      oracle->missing.push_back(x);
    }
    return {kInf};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {lower, upper};
  }
  std::string get_name() const { return "gainsched ask/tell bridge"; }
};

class PagmoBridge final : public Optimizer {
 public:
  explicit PagmoBridge(const OptimizerArgs& args) : settings_(args.settings), random_(0) {}
  explicit PagmoBridge(const AlgorithmSettings& settings) : settings_(settings), random_(0) {}
  PagmoBridge(const PagmoBridge&) = delete;  // the problem copies point at *oracle_
  PagmoBridge& operator=(const PagmoBridge&) = delete;

  void start(const SearchBox& box, std::uint64_t seed, std::size_t evaluation_budget) override {
    check_search_box(box, "pagmo");
    box_ = box;
    seed_ = seed;
    history_.clear();
    random_.reseed(derive_seed(seed, {0}));
    budget_ = evaluation_budget;
    evaluations_ = 0;
    generations_ = 0;
    converged_ = false;
    *oracle_ = Oracle{};
    pending_.clear();
    asked_ = 0;
    initial_.clear();
    best_cost_ = kInf;
    best_ = box.centre();
    oracle_->generation_size = settings_.population();
    oracle_->stop_after_missing_generation = settings_.replays_from_start();
    guarded([&] {
      // Enough generations to spend the budget when replaying from the start.
      const std::size_t generations =
          settings_.generations().value_or(evaluation_budget / settings_.population() + 1);
      // pagmo seeds are 32 bits; derive them so nearby run seeds do not share streams.
      algorithm_ = settings_.make(static_cast<unsigned>(derive_seed(seed, {1})),
                                  static_cast<unsigned>(std::min<std::size_t>(
                                      generations, std::numeric_limits<unsigned>::max())));
      population_ =
          pagmo::population(pagmo::problem(BridgeProblem{oracle_.get(), box.lower, box.upper}), 0u,
                            static_cast<unsigned>(derive_seed(seed, {2})));
    });
    started_ = true;
  }

  bool finished() const override {
    return evaluations_ >= budget_ || converged_ ||
           (settings_.generations() && generations_ >= *settings_.generations());
  }

  std::vector<Candidate> ask() override {
    check_ask("pagmo", started_, asked_);
    if (finished())
      return {};
    const std::size_t left = budget_ - evaluations_;
    if (population_.size() == 0) {
      initial_.assign(std::min(settings_.population(), left), Candidate(box_.dimension()));
      for (auto& x : initial_) {
        for (std::size_t i = 0; i < x.size(); ++i)
          x[i] = random_.uniform(box_.lower[i], box_.upper[i]);
      }
      // A warm start replaces the first individuals of the initial population, after the draw.
      put_starting_points(box_, initial_);
      asked_ = initial_.size();
      return initial_;
    }
    while (true) {
      oracle_->missing.clear();
      oracle_->calls = 0;
      oracle_->first_miss.reset();
      pagmo::algorithm trial_algorithm = algorithm_;
      pagmo::population evolved;
      try {
        guarded([&] { evolved = trial_algorithm.evolve(population_); });
      } catch (const StopPass&) {
      }
      if (settings_.replays_from_start()) {
        generations_ =
            (oracle_->first_miss ? *oracle_->first_miss : oracle_->calls) / settings_.population();
        // A pass without a miss is the whole run: pagmo stopped or used up its generations.
        if (!oracle_->first_miss)
          converged_ = true;
      }
      if (!oracle_->missing.empty()) {
        pending_ = oracle_->missing;
        if (pending_.size() > left)
          pending_.resize(left);
        asked_ = pending_.size();
        std::vector<Candidate> batch = pending_;
        for (auto& x : batch) {
          for (std::size_t i = 0; i < x.size(); ++i)
            x[i] = std::clamp(x[i], box_.lower[i], box_.upper[i]);
        }
        return batch;
      }
      if (settings_.replays_from_start())
        return {};
      // Every cost was known: this pass is the real generation.
      algorithm_ = std::move(trial_algorithm);
      population_ = std::move(evolved);
      oracle_->told.clear();
      ++generations_;
      if (oracle_->calls == 0)
        converged_ = true;
      if (finished())
        return {};
    }
  }

  void tell(std::span<const Candidate> candidates, std::span<const double> costs) override {
    check_tell("pagmo", candidates.size(), costs.size(), asked_);
    for (std::size_t i = 0; i < costs.size(); ++i) {
      const double cost = std::isnan(costs[i]) ? kInf : costs[i];
      if (cost < best_cost_) {
        best_cost_ = cost;
        best_ = candidates[i];
      }
    }
    if (population_.size() == 0) {
      // Members past a budget cut never reach pagmo: it is finished anyway.
      if (costs.size() == settings_.population()) {
        guarded([&] {
          for (std::size_t i = 0; i < costs.size(); ++i) {
            population_.push_back(initial_[i], {std::isnan(costs[i]) ? kInf : costs[i]});
          }
        });
      }
      initial_.clear();
    } else {
      for (std::size_t i = 0; i < costs.size(); ++i) {
        oracle_->told[key_of(pending_[i])] = std::isnan(costs[i]) ? kInf : costs[i];
      }
      pending_.clear();
    }
    history_.push_back({digest_of(candidates), std::vector<double>(costs.begin(), costs.end())});
    evaluations_ += costs.size();
    asked_ = 0;
  }

  const Candidate& best_candidate() const override { return best_; }
  double best_cost() const override { return best_cost_; }
  std::size_t evaluations() const override { return evaluations_; }

  nlohmann::json save_state() const override {
    if (!started_)
      throw Error("pagmo: save_state() before start()");
    if (asked_ != 0)
      throw Error("pagmo: save_state() between ask() and tell(): the asked batch has no costs");
    nlohmann::json batches = nlohmann::json::array();
    for (const ToldBatch& told : history_) {
      batches.push_back(
          {{"digest", told.digest}, {"costs", exact_json(std::span<const double>(told.costs))}});
    }
    nlohmann::json state = saved_state_header("pagmo", 1, settings_.to_json(), box_);
    state.update(saved_progress_json({budget_, evaluations_, best_cost_}));
    state.update({{"seed", seed_}, {"batches", std::move(batches)}});
    return state;
  }

  void load_state(const nlohmann::json& state) override {
    // Replayed into a fresh bridge, taken over only when the whole run matched: a refused state
    // leaves this one as it was.
    auto replay = std::make_unique<PagmoBridge>(settings_);
    load_saved_state("pagmo", [&] {
      check_saved_state_header(state, "pagmo", 1, settings_.to_json());
      const SearchBox box = saved_search_box(state, "pagmo");
      const auto seed = state.at("seed").get<std::uint64_t>();
      const SavedProgress saved = saved_progress(state, "pagmo");
      const auto& batches = state.at("batches");
      if (!batches.is_array())
        throw Error("pagmo: not a valid saved state: 'batches' is not a list");
      replay->start(box, seed, saved.budget);
      for (std::size_t b = 0; b < batches.size(); ++b) {
        const auto digest = batches[b].at("digest").get<std::uint64_t>();
        const std::vector<double> costs = exact_doubles(batches[b].at("costs"), "pagmo costs");
        const std::vector<Candidate> candidates =
            replay->finished() ? std::vector<Candidate>{} : replay->ask();
        if (candidates.size() != costs.size() || digest_of(candidates) != digest) {
          throw Error(fmt::format(
              "pagmo: the saved run does not replay: its batch {} of {} comes out differently "
              "({} candidates now, {} saved; a state from another build of pagmo or of the "
              "standard library?)",
              b + 1, batches.size(), candidates.size(), costs.size()));
        }
        replay->tell(candidates, costs);
      }
      if (replay->evaluations_ != saved.evaluations ||
          std::bit_cast<std::uint64_t>(replay->best_cost_) !=
              std::bit_cast<std::uint64_t>(saved.best_cost)) {
        throw Error(fmt::format(
            "pagmo: the saved run does not replay: it ends at {} evaluations "
            "and best cost {}, the state says {} and {}",
            replay->evaluations_, replay->best_cost_, saved.evaluations, saved.best_cost));
      }
    });
    take_run(*replay);
  }

 private:
  // Every member but the settings (which are the same), from a bridge about to be dropped. The
  // oracle moves with its address, so the problem inside the population keeps pointing at it.
  void take_run(PagmoBridge& other) {
    box_ = std::move(other.box_);
    random_ = other.random_;
    started_ = other.started_;
    seed_ = other.seed_;
    budget_ = other.budget_;
    evaluations_ = other.evaluations_;
    generations_ = other.generations_;
    converged_ = other.converged_;
    oracle_ = std::move(other.oracle_);
    algorithm_ = std::move(other.algorithm_);
    population_ = std::move(other.population_);
    initial_ = std::move(other.initial_);
    pending_ = std::move(other.pending_);
    asked_ = other.asked_;
    best_ = std::move(other.best_);
    best_cost_ = other.best_cost_;
    history_ = std::move(other.history_);
  }

  // pagmo reports through std exceptions; the engine expects gainsched's.
  template <class Call>
  void guarded(Call&& call) {
    try {
      call();
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw Error(fmt::format("pagmo {}: {}", settings_.name(), e.what()));
    }
  }

  AlgorithmSettings settings_;
  SearchBox box_;
  Random random_;
  bool started_ = false;
  std::uint64_t seed_ = 0;
  std::size_t budget_ = 0;
  std::size_t evaluations_ = 0;
  std::size_t generations_ = 0;
  bool converged_ = false;
  // On the heap: load_state() moves it from the bridge it replayed into, address and all.
  std::unique_ptr<Oracle> oracle_ = std::make_unique<Oracle>();
  pagmo::algorithm algorithm_;
  pagmo::population population_;
  std::vector<Candidate> initial_;
  std::vector<pagmo::vector_double> pending_;
  std::size_t asked_ = 0;
  Candidate best_;
  double best_cost_ = kInf;
  // Every batch told since start(), which is what save_state() writes.
  struct ToldBatch {
    std::uint64_t digest;
    std::vector<double> costs;
  };
  std::vector<ToldBatch> history_;
};

}  // namespace
}  // namespace gs::optimizers

GAINSCHED_EXPORT_OPTIMIZER(gs::optimizers::PagmoBridge, "pagmo", "1.0.0",
                           "pagmo2's cmaes, xnes, sade, pso_gen and de1220 through ask/tell")
