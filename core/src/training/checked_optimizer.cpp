#include "checked_optimizer.hpp"

#include <cmath>

#include <fmt/format.h>

#include "gainsched/crash_report.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"

namespace gs::detail {

CheckedOptimizer::CheckedOptimizer(PluginPtr<Optimizer> optimizer, const ParameterSpace& space,
                                   std::size_t budget, bool capped,
                                   std::vector<Candidate> starting_points)
    : optimizer_(std::move(optimizer)),
      box_{space.lower, space.upper, std::move(starting_points)},
      names_(space.names),
      budget_(budget),
      capped_(capped) {}

template <class Call>
auto CheckedOptimizer::call(const char* what, Call&& call) const {
  const PluginSite& site = optimizer_.site();
  try {
    const PluginCallScope scope(site, what);
    return call();
  } catch (const ConfigError&) {
    throw;  // bad settings, reported where they are written
  } catch (const PluginError&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginFailure(fmt::format("{} failed in {}: {}", site.label(), what, e.what()));
  } catch (...) {
    throw PluginFailure(
        fmt::format("{} threw a non-standard exception (not derived from std::exception) in {}",
                    site.label(), what));
  }
}

void CheckedOptimizer::start(std::uint64_t seed) {
  call("start()", [&] {
    optimizer_->start(box_, seed, budget_);
    return 0;
  });
  evaluations_ = 0;
}

void CheckedOptimizer::load_state(const nlohmann::json& state) {
  try {
    const PluginCallScope scope(optimizer_.site(), "load_state()");
    optimizer_->load_state(state);
  } catch (const std::exception& e) {
    // The checkpoint is the input here: one the optimizer refuses is bad input, not a failure.
    throw ConfigError(fmt::format("{} cannot continue from the checkpoint's state: {}",
                                  optimizer_.site().label(), e.what()));
  }
  const std::size_t told = call("evaluations()", [&] { return optimizer_->evaluations(); });
  if (told > budget_) {
    throw ConfigError(
        fmt::format("{}: the checkpoint's state has {} evaluations, more than the "
                    "budget of {}",
                    optimizer_.site().label(), told, budget_));
  }
  evaluations_ = told;
}

nlohmann::json CheckedOptimizer::save_state() const {
  const PluginCallScope scope(optimizer_.site(), "save_state()");
  return optimizer_->save_state();
}

bool CheckedOptimizer::finished() const {
  return call("finished()", [&] { return optimizer_->finished(); });
}

std::vector<Candidate> CheckedOptimizer::ask() {
  std::vector<Candidate> batch = call("ask()", [&] { return optimizer_->ask(); });
  const std::string_view label = optimizer_.site().label();
  if (batch.empty()) {
    throw PluginFailure(
        fmt::format("{}: ask() returned no candidates although finished() is "
                    "false (after {} evaluations)",
                    label, evaluations_));
  }
  const std::size_t left = budget_ - evaluations_;
  if (batch.size() > left) {
    throw PluginFailure(fmt::format(
        "{}: ask() returned {} candidates with {} evaluations left of the budget of {}{}; an "
        "optimizer never asks beyond its budget, and reports finished() once it is spent",
        label, batch.size(), left, budget_,
        capped_ ? " (the cap of a training whose evaluations the optimizer sets)" : ""));
  }
  for (const auto& candidate : batch)
    check_candidate(candidate, "ask() returned a candidate");
  return batch;
}

void CheckedOptimizer::tell(std::span<const Candidate> candidates, std::span<const double> costs) {
  call("tell()", [&] {
    optimizer_->tell(candidates, costs);
    return 0;
  });
  evaluations_ += candidates.size();
  const std::size_t counted = call("evaluations()", [&] { return optimizer_->evaluations(); });
  if (counted != evaluations_) {
    throw PluginFailure(fmt::format("{}: evaluations() is {} after {} evaluations were told",
                                    optimizer_.site().label(), counted, evaluations_));
  }
}

Candidate CheckedOptimizer::best_candidate() const {
  const std::string_view label = optimizer_.site().label();
  if (evaluations_ == 0) {
    throw PluginFailure(fmt::format(
        "{}: finished() was true before any candidate was evaluated: nothing was trained", label));
  }
  Candidate best = call("best_candidate()", [&] { return optimizer_->best_candidate(); });
  check_candidate(best, "best_candidate() is");
  return best;
}

double CheckedOptimizer::best_cost() const {
  const double cost = call("best_cost()", [&] { return optimizer_->best_cost(); });
  if (std::isnan(cost)) {
    throw PluginFailure(fmt::format("{}: best_cost() is NaN after {} evaluations",
                                    optimizer_.site().label(), evaluations_));
  }
  return cost;
}

void CheckedOptimizer::check_candidate(const Candidate& candidate, const char* source) const {
  const std::string_view label = optimizer_.site().label();
  if (candidate.size() != box_.dimension()) {
    throw PluginFailure(fmt::format("{}: {} of {} values for {} parameters", label, source,
                                    candidate.size(), box_.dimension()));
  }
  for (std::size_t i = 0; i < candidate.size(); ++i) {
    const double value = candidate[i];
    if (!std::isfinite(value)) {
      throw PluginFailure(fmt::format("{}: {} whose {} is {}, expected a finite number", label,
                                      source, names_[i], value));
    }
    if (value < box_.lower[i] || value > box_.upper[i]) {
      throw PluginFailure(fmt::format("{}: {} whose {} = {} lies outside the box [{}, {}]", label,
                                      source, names_[i], value, box_.lower[i], box_.upper[i]));
    }
  }
}

}  // namespace gs::detail
