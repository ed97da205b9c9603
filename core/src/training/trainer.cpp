#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "checked_optimizer.hpp"
#include "gainsched/engine/distributed/distributed.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/training/fingerprint.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "gainsched/version.hpp"
#include "loop/median.hpp"

namespace gs {

namespace {

constexpr const char* kCheckpointFormat = "gainsched-training-checkpoint";

nlohmann::json parameters_json(const ParameterSpace& space) {
  return {{"names", space.names},
          {"lower", exact_json(std::span<const double>(space.lower))},
          {"upper", exact_json(std::span<const double>(space.upper))}};
}

TrainingOutcome lead_training(const Experiment& experiment, const std::string& controller,
                              const TrainingSpec& spec, const TrainingRunOptions& options,
                              FitnessEvaluator& evaluator,
                              std::chrono::steady_clock::time_point started);

// The experiment's loading created this optimizer once already; a look-up failing now (the file
// went away) is still about what the experiment names: bad input.
PluginPtr<Optimizer> create_optimizer(const Experiment& experiment, const TrainingSpec& spec) {
  try {
    return experiment.loader().create_optimizer(spec.optimizer,
                                                OptimizerArgs{spec.optimizer_settings});
  } catch (const PluginFailure&) {
    throw;
  } catch (const PluginError& e) {
    throw ConfigError(fmt::format("training.optimizer: {}", e.what()));
  }
}

}  // namespace

nlohmann::json training_fingerprint(const TrainingSpec& spec) {
  nlohmann::json fingerprint = {{"optimizer", spec.optimizer},
                                {"settings", canonical_json(spec.optimizer_settings)},
                                {"scenarios", spec.scenarios},
                                {"episodes", spec.episodes},
                                {"evaluations", spec.evaluations},
                                {"noise", spec.noise},
                                {"failure_cost", exact_json(spec.failure_cost)},
                                {"seed", spec.seed},
                                {"budget", spec.budget}};
  // Only when set, so that checkpoints written before the key existed still resume.
  if (spec.constraint_penalty) {
    const ConstraintPenalty& penalty = *spec.constraint_penalty;
    fingerprint["constraint_penalty"] = {{"weight", exact_json(penalty.weight)},
                                         {"form", to_string(penalty.form)},
                                         {"failure_cost", exact_json(penalty.failure_cost)}};
  }
  if (!spec.randomise.empty()) {
    nlohmann::json drawn = nlohmann::json::array();
    for (const ParameterDistribution& d : spec.randomise) {
      drawn.push_back({d.name, static_cast<int>(d.kind), exact_json(d.mean), exact_json(d.std_dev),
                       exact_json(d.low), exact_json(d.high)});
    }
    fingerprint["randomise"] = drawn;
  }
  if (spec.start_configured)
    fingerprint["start"] = "configured";
  if (spec.cloning) {
    fingerprint["start"] = "cloned";
    fingerprint["cloning"] = {{"teacher", spec.cloning->teacher},
                              {"iterations", spec.cloning->iterations},
                              {"learning_rate", exact_json(spec.cloning->learning_rate)},
                              {"initial_range", exact_json(spec.cloning->initial_range)}};
  }
  return fingerprint;
}

nlohmann::json to_json(const TrainingCheckpoint& checkpoint) {
  nlohmann::json curve = to_json(checkpoint.curve);
  nlohmann::json json = {{"format", kCheckpointFormat},
                         {"version", TrainingCheckpoint::kFormatVersion},
                         {"gainsched_version", kVersion},
                         {"experiment", checkpoint.experiment},
                         {"controller", checkpoint.controller},
                         {"spec", checkpoint.spec},
                         {"parameters", checkpoint.parameters},
                         {"next_batch", checkpoint.next_batch},
                         {"failures", checkpoint.failures},
                         {"seconds", exact_json(checkpoint.seconds)},
                         {"curve", std::move(curve)},
                         {"optimizer_state", checkpoint.optimizer_state},
                         {"fingerprint", checkpoint.fingerprint}};
  if (checkpoint.violating)
    json["violating_evaluations"] = to_json(*checkpoint.violating);
  return json;
}

TrainingCheckpoint checkpoint_from_json(const nlohmann::json& json, const std::string& source) {
  try {
    if (!json.is_object() || json.value("format", "") != kCheckpointFormat) {
      throw ConfigError(fmt::format("{}: not a gainsched training checkpoint", source));
    }
    if (json.at("version") != TrainingCheckpoint::kFormatVersion) {
      throw ConfigError(fmt::format("{}: checkpoint format version {}, this gainsched reads {}",
                                    source, json.at("version").dump(),
                                    TrainingCheckpoint::kFormatVersion));
    }
    TrainingCheckpoint checkpoint;
    checkpoint.experiment = json.at("experiment").get<std::string>();
    checkpoint.controller = json.at("controller").get<std::string>();
    checkpoint.spec = json.at("spec");
    checkpoint.parameters = json.at("parameters");
    checkpoint.next_batch = json.at("next_batch").get<std::size_t>();
    checkpoint.failures = json.at("failures").get<std::size_t>();
    checkpoint.seconds = exact_double(json.at("seconds"), "seconds");
    checkpoint.curve = learning_curve_from_json(json.at("curve"));
    if (checkpoint.curve.size() != checkpoint.next_batch) {
      throw ConfigError(
          fmt::format("{}: the checkpoint's curve has {} batches, its next batch "
                      "is {}",
                      source, checkpoint.curve.size(), checkpoint.next_batch));
    }
    checkpoint.optimizer_state = json.at("optimizer_state");
    checkpoint.fingerprint = json.at("fingerprint");
    if (json.contains("violating_evaluations"))
      checkpoint.violating = violating_evaluations_from_json(json.at("violating_evaluations"));
    return checkpoint;
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(fmt::format("{}: not a valid training checkpoint: {}", source, e.what()));
  }
}

TrainingCheckpoint read_checkpoint(const std::filesystem::path& file) {
  const std::string text = read_file(file);
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(fmt::format("{}: not valid JSON: {}", file.string(), e.what()));
  }
  return checkpoint_from_json(json, file.string());
}

void check_checkpoint_matches(const TrainingCheckpoint& checkpoint, const std::string& experiment,
                              const std::string& controller, const TrainingSpec& spec) {
  std::vector<std::string> differences;
  if (checkpoint.experiment != experiment) {
    differences.push_back(
        fmt::format("experiment '{}' (checkpoint: '{}')", experiment, checkpoint.experiment));
  }
  if (checkpoint.controller != controller) {
    differences.push_back(
        fmt::format("controller '{}' (checkpoint: '{}')", controller, checkpoint.controller));
  }
  const nlohmann::json now = training_fingerprint(spec);
  for (const auto& [key, value] : now.items()) {
    const auto saved = checkpoint.spec.find(key);
    if (saved == checkpoint.spec.end() || *saved != value) {
      differences.push_back(fmt::format("training {} {} (checkpoint: {})", key, value.dump(),
                                        saved == checkpoint.spec.end() ? "absent" : saved->dump()));
    }
  }
  if (!differences.empty()) {
    throw ConfigError(fmt::format("the checkpoint is of another training; this run has {}",
                                  fmt::join(differences, "; ")));
  }
}

void require_checkpoint_fingerprint(const TrainingCheckpoint& checkpoint,
                                    const nlohmann::json& fingerprint) {
  require_same_fingerprint(fingerprint, checkpoint.fingerprint, "the checkpoint",
                           "resume with the experiment as it was, or start the training again "
                           "(--force, or another --out)");
}

TrainingOutcome train(const Experiment& experiment, const std::string& controller,
                      const TrainingSpec& spec, std::size_t threads,
                      const TrainingProgress& progress) {
  TrainingRunOptions options;
  options.threads = threads;
  options.progress = progress;
  return train(experiment, controller, spec, options);
}

TrainingOutcome train(const Experiment& experiment, const std::string& controller,
                      const TrainingSpec& spec, const TrainingRunOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  // Every rank of a distributed run evaluates (this constructor is collective), but rank 0 alone
  // runs the optimizer, writes checkpoints and reports progress; the others serve until it sends
  // them the outcome.
  FitnessEvaluator evaluator(experiment, controller, spec, options.threads);
  if (!evaluator.leads())
    return training_outcome_from_json(nlohmann::json::parse(evaluator.serve()));
  try {
    TrainingOutcome outcome =
        lead_training(experiment, controller, spec, options, evaluator, started);
    evaluator.finish(to_json(outcome).dump());
    return outcome;
  } catch (...) {
    evaluator.fail(distributed::exit_status(std::current_exception()));
    throw;
  }
}

namespace {

TrainingOutcome lead_training(const Experiment& experiment, const std::string& controller,
                              const TrainingSpec& spec, const TrainingRunOptions& options,
                              FitnessEvaluator& evaluator,
                              std::chrono::steady_clock::time_point started) {
  // A checkpoint that could never be written is refused before the first batch, not after it.
  if (!options.checkpoint_file.empty())
    check_write_target(options.checkpoint_file, WriteTarget::file);
  const TrainingCheckpoint* resume = options.resume_from ? &*options.resume_from : nullptr;
  const nlohmann::json fingerprint = experiment_fingerprint(experiment, controller);
  if (resume) {
    check_checkpoint_matches(*resume, experiment.name(), controller, spec);
    require_checkpoint_fingerprint(*resume, fingerprint);
  }
  const double seconds_before = resume ? resume->seconds : 0.0;
  const auto elapsed = [&] {
    return seconds_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };

  const ParameterSpace space = evaluator.parameter_space();
  if (space.size() == 0) {
    throw ConfigError(
        fmt::format("controller '{}' has no tunable parameters to train", controller));
  }
  const nlohmann::json parameters = parameters_json(space);
  if (resume && resume->parameters != parameters) {
    throw ConfigError(
        fmt::format("the checkpoint is of another training: controller '{}' now "
                    "has other parameters or bounds than when it was saved",
                    controller));
  }
  const bool capped = spec.evaluations == 0;
  std::vector<Candidate> starting_points;
  if (spec.start_configured)
    starting_points.push_back(experiment.create_controller(controller)->parameters());
  std::optional<ClonedPolicy> cloned;
  if (spec.cloning) {
    cloned = clone_teacher(experiment, controller, spec);
    starting_points.push_back(cloned->parameters);
  }
  detail::CheckedOptimizer optimizer(create_optimizer(experiment, spec), space,
                                     capped ? kMaxTrainingEvaluations : spec.evaluations, capped,
                                     std::move(starting_points));
  const std::string& name = optimizer.name();
  optimizer.start(spec.seed);

  TrainingOutcome outcome;
  outcome.threads = evaluator.threads();
  if (cloned)
    outcome.cloning = std::move(cloned->report);
  std::size_t first_batch = 0;
  std::size_t failures_before = 0;
  ViolatingEvaluations violating_before;
  if (resume) {
    violating_before = resume->violating.value_or(ViolatingEvaluations{});
    optimizer.load_state(resume->optimizer_state);
    outcome.curve = resume->curve;
    first_batch = resume->next_batch;
    failures_before = resume->failures;
    outcome.resumed_at_batch = first_batch;
  }

  bool checkpoints = !options.checkpoint_file.empty() && spec.checkpoint_every > 0;
  if (checkpoints) {
    // Asked once up front, so an optimizer that cannot save its state (the pagmo bridge) costs a
    // warning at the start rather than a failed run at the first checkpoint.
    try {
      (void)optimizer.save_state();
    } catch (const std::exception& e) {
      checkpoints = false;
      if (options.warning) {
        options.warning(
            fmt::format("optimizer plugin '{}' cannot save its state, so this run "
                        "writes no checkpoints and cannot be resumed: {}",
                        name, e.what()));
      }
    }
  }
  const auto violating_so_far = [&]() -> std::optional<ViolatingEvaluations> {
    const std::optional<ViolatingEvaluations> now = evaluator.violating();
    if (!now)
      return std::nullopt;
    return ViolatingEvaluations{violating_before.any + now->any, violating_before.hard + now->hard};
  };
  const auto write_checkpoint = [&](std::size_t next_batch) {
    TrainingCheckpoint checkpoint;
    checkpoint.experiment = experiment.name();
    checkpoint.controller = controller;
    checkpoint.spec = training_fingerprint(spec);
    checkpoint.fingerprint = fingerprint;
    checkpoint.parameters = parameters;
    checkpoint.next_batch = next_batch;
    try {
      checkpoint.optimizer_state = optimizer.save_state();
    } catch (const std::exception& e) {
      throw PluginFailure(
          fmt::format("optimizer plugin '{}' failed in save_state(): {}", name, e.what()));
    }
    checkpoint.curve = outcome.curve;
    checkpoint.failures = failures_before + evaluator.failures();
    checkpoint.violating = violating_so_far();
    checkpoint.seconds = elapsed();
    write_file_atomically(options.checkpoint_file, to_json(checkpoint).dump(1) + "\n");
    ++outcome.checkpoints_written;
  };

  for (std::size_t batch = first_batch; !optimizer.finished(); ++batch) {
    const std::vector<Candidate> candidates = optimizer.ask();
    const std::vector<double> costs = evaluator.evaluate(candidates, batch);
    optimizer.tell(candidates, costs);
    LearningCurvePoint point;
    point.batch = batch;
    point.evaluations = optimizer.evaluations();
    point.batch_best = *std::min_element(costs.begin(), costs.end());
    point.batch_median = detail::median_of(costs);
    point.best = optimizer.best_cost();
    point.seconds = elapsed();
    outcome.curve.push_back(point);
    if (checkpoints && (batch + 1) % spec.checkpoint_every == 0)
      write_checkpoint(batch + 1);
    if (options.progress)
      options.progress(point, spec.evaluations);
  }
  outcome.best = optimizer.best_candidate();
  outcome.best_cost = optimizer.best_cost();
  outcome.evaluations = optimizer.evaluations();
  outcome.failures = failures_before + evaluator.failures();
  outcome.violating = violating_so_far();
  outcome.seconds = elapsed();
  return outcome;
}

}  // namespace

}  // namespace gs
