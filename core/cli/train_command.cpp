#include <cstdio>
#include <filesystem>
#include <mutex>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "gainsched/atomic_file.hpp"
#include "gainsched/error.hpp"
#include "gainsched/experiment.hpp"
#include "gainsched/training.hpp"
#include "gainsched/version.hpp"
#include "output.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

std::string default_trainable(const Experiment& experiment) {
  for (const auto& spec : experiment.controllers()) {
    if (spec.training) return spec.name;
  }
  throw ConfigError(fmt::format("{}: no controller has a training section",
                                experiment.document().file().string()));
}

std::string format_duration(double seconds) {
  if (seconds < 60) return fmt::format("{:.1f} s", seconds);
  return fmt::format("{}m{:02}s", static_cast<int>(seconds / 60), static_cast<int>(seconds) % 60);
}

void write_learning_curve(const fs::path& file, const std::vector<LearningCurvePoint>& curve) {
  std::string text = "batch,evaluations,best,batch_best,batch_median,seconds\n";
  for (const auto& p : curve) {
    text += fmt::format("{},{},{:.17g},{:.17g},{:.17g},{:.6f}\n", p.batch, p.evaluations, p.best,
                        p.batch_best, p.batch_median, p.seconds);
  }
  write_file_atomically(file, text);
}

}  // namespace

int train(const TrainOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const std::string controller =
      options.controller.empty() ? default_trainable(*experiment) : options.controller;
  TrainingSpec spec = experiment->training(controller, options.budget);
  if (options.seed) spec.seed = *options.seed;
  const fs::path out = options.out.empty()
                           ? fs::path("results") / experiment->name() /
                                 fmt::format("train-{}-seed{}", controller, spec.seed)
                           : fs::path(options.out);
  prepare_output(out, {"policy.json", "learning_curve.csv", "summary.json"}, options.force);

  std::fprintf(stderr, "%s\n",
               fmt::format("training '{}' with {} on {} ({} episode(s) per evaluation, budget {}, "
                           "seed {})",
                           controller, spec.optimizer, fmt::join(spec.scenarios, " + "),
                           spec.episodes,
                           spec.evaluations == 0 ? std::string("set by the optimizer")
                                                 : fmt::format("{} evaluations", spec.evaluations),
                           spec.seed)
                   .c_str());
  double last_print = -1.0;
  const auto progress = [&](const LearningCurvePoint& p, std::size_t budget) {
    const bool last = budget != 0 && p.evaluations >= budget;
    if (p.seconds - last_print < 0.5 && !last && p.batch != 0) return;
    last_print = p.seconds;
    std::string remaining;
    if (budget != 0 && p.evaluations > 0) {
      remaining = fmt::format(", ~{} left",
                              format_duration(p.seconds / static_cast<double>(p.evaluations) *
                                              static_cast<double>(budget - std::min(budget, p.evaluations))));
    }
    std::fprintf(stderr, "%s\n",
                 fmt::format("  batch {:4}  evaluations {:6}{}  best {:.6g}  batch best {:.6g}  "
                             "median {:.6g}  {}{}",
                             p.batch, p.evaluations,
                             budget != 0 ? fmt::format("/{}", budget) : std::string(), p.best,
                             p.batch_best, p.batch_median, format_duration(p.seconds), remaining)
                     .c_str());
  };
  const TrainingOutcome outcome = gs::train(*experiment, controller, spec, options.threads, progress);

  auto policy = experiment->create_controller(controller);
  policy->set_parameters(outcome.best);
  nlohmann::json saved = policy->save();
  const nlohmann::json about{{"controller", controller},
                             {"plugin", experiment->controller_spec(controller).plugin},
                             {"experiment", experiment->name()},
                             {"optimizer", spec.optimizer},
                             {"budget", spec.budget},
                             {"seed", spec.seed},
                             {"best_cost", outcome.best_cost},
                             {"evaluations", outcome.evaluations},
                             {"gainsched_version", kVersion}};
  saved["gainsched"] = about;
  write_file_atomically(out / "policy.json", saved.dump(1) + "\n");
  write_learning_curve(out / "learning_curve.csv", outcome.curve);
  nlohmann::json summary = about;
  summary["scenarios"] = spec.scenarios;
  summary["episodes"] = spec.episodes;
  summary["failed_evaluations"] = outcome.failures;
  summary["threads"] = outcome.threads;
  summary["wall_seconds"] = outcome.seconds;
  summary["experiment_file"] = fs::absolute(options.experiment).string();
  write_file_atomically(out / "summary.json", summary.dump(2) + "\n");

  std::printf("%s\n", fmt::format("{}: best cost {:.10g} after {} evaluations in {} ({} thread(s){})",
                                  controller, outcome.best_cost, outcome.evaluations,
                                  format_duration(outcome.seconds), outcome.threads,
                                  outcome.failures ? fmt::format(", {} failed evaluations",
                                                                 outcome.failures)
                                                   : std::string())
                          .c_str());
  std::printf("results in %s (policy.json, learning_curve.csv, summary.json)\n", out.string().c_str());
  return 0;
}

}  // namespace gs::cli
