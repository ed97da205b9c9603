#include <algorithm>
#include <numeric>

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "gainsched/experiment.hpp"
#include "gainsched/random.hpp"
#include "gainsched/training.hpp"

namespace gs {

FitnessEvaluator::FitnessEvaluator(const Experiment& experiment, const std::string& controller,
                                   const TrainingSpec& spec, std::size_t threads)
    : spec_(spec), pool_(threads) {
  for (const auto& name : spec_.scenarios) scenarios_.push_back(&experiment.scenario(name));
  for (std::size_t w = 0; w < pool_.size(); ++w) {
    workers_.push_back(std::make_unique<ClosedLoop>(experiment.plant(), experiment.loop(),
                                                    experiment.integrator(),
                                                    experiment.create_controller(controller)));
  }
  failures_.assign(pool_.size(), 0);
}

FitnessEvaluator::~FitnessEvaluator() = default;

ParameterSpace FitnessEvaluator::parameter_space() const {
  return workers_.front()->controller().parameter_space();
}

std::size_t FitnessEvaluator::failures() const {
  return std::accumulate(failures_.begin(), failures_.end(), std::size_t{0});
}

double FitnessEvaluator::fitness(ClosedLoop& loop, const Candidate& candidate, std::size_t batch,
                                 std::size_t member) {
  loop.controller().set_parameters(candidate);
  double sum = 0.0;
  for (std::size_t episode = 0; episode < spec_.episodes; ++episode) {
    for (std::size_t s = 0; s < scenarios_.size(); ++s) {
      const std::uint64_t seed = derive_seed(spec_.seed, {batch, member, episode, s});
      sum += loop.total_cost(*scenarios_[s], seed, spec_.noise);
    }
  }
  return sum / static_cast<double>(spec_.episodes);
}

std::vector<double> FitnessEvaluator::evaluate(const std::vector<Candidate>& candidates,
                                               std::size_t batch) {
  std::vector<double> costs(candidates.size());
  pool_.run(candidates.size(), [&](std::size_t member, std::size_t worker) {
    try {
      costs[member] = fitness(*workers_[worker], candidates[member], batch, member);
    } catch (const IntegrationError&) {
      // A candidate that drives the plant where the integrator cannot follow is a bad
      // candidate, not a failed run: it gets the failure cost and training goes on.
      costs[member] = spec_.failure_cost;
      ++failures_[worker];
    }
  });
  return costs;
}

double FitnessEvaluator::evaluate_one(const Candidate& candidate, std::size_t batch,
                                      std::size_t member) {
  return fitness(*workers_.front(), candidate, batch, member);
}

}  // namespace gs
