#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "gainsched/experiment.hpp"
#include "gainsched/training.hpp"

namespace gs {

namespace {

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2 == 1) return *middle;
  const double upper = *middle;
  const double lower = *std::max_element(values.begin(), middle);
  return 0.5 * (lower + upper);
}

}  // namespace

TrainingOutcome train(const Experiment& experiment, const std::string& controller,
                      const TrainingSpec& spec, std::size_t threads,
                      const TrainingProgress& progress) {
  const auto started = std::chrono::steady_clock::now();
  FitnessEvaluator evaluator(experiment, controller, spec, threads);
  const ParameterSpace space = evaluator.parameter_space();
  if (space.size() == 0) {
    throw ConfigError(fmt::format("controller '{}' has no tunable parameters to train", controller));
  }
  auto optimizer = experiment.loader().create_optimizer(spec.optimizer,
                                                        OptimizerArgs{spec.optimizer_settings});
  const std::size_t budget =
      spec.evaluations == 0 ? std::numeric_limits<std::size_t>::max() : spec.evaluations;
  const std::string& name = optimizer.plugin_name();
  const auto plugin_call = [&](const char* what, auto&& call) {
    try {
      return call();
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw PluginFailure(fmt::format("optimizer plugin '{}' failed in {}: {}", name, what, e.what()));
    }
  };
  plugin_call("start", [&] {
    optimizer->start(SearchBox{space.lower, space.upper}, spec.seed, budget);
    return 0;
  });

  TrainingOutcome outcome;
  outcome.threads = evaluator.threads();
  for (std::size_t batch = 0; !plugin_call("finished", [&] { return optimizer->finished(); });
       ++batch) {
    std::vector<Candidate> candidates = plugin_call("ask", [&] { return optimizer->ask(); });
    if (candidates.empty()) break;
    for (const auto& c : candidates) {
      if (c.size() != space.size()) {
        throw PluginFailure(fmt::format("optimizer plugin '{}' proposed a candidate of {} values "
                                        "for {} parameters",
                                        name, c.size(), space.size()));
      }
    }
    const std::vector<double> costs = evaluator.evaluate(candidates, batch);
    plugin_call("tell", [&] {
      optimizer->tell(candidates, costs);
      return 0;
    });
    LearningCurvePoint point;
    point.batch = batch;
    point.evaluations = optimizer->evaluations();
    point.batch_best = *std::min_element(costs.begin(), costs.end());
    point.batch_median = median(costs);
    point.best = optimizer->best_cost();
    point.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    outcome.curve.push_back(point);
    if (progress) progress(point, spec.evaluations);
  }
  outcome.best = optimizer->best_candidate();
  outcome.best_cost = optimizer->best_cost();
  outcome.evaluations = optimizer->evaluations();
  outcome.failures = evaluator.failures();
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return outcome;
}

}  // namespace gs
