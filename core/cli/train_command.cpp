#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <system_error>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "command_options.hpp"
#include "commands.hpp"
#include "gainsched/engine/distributed/distributed.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/study/policy_file.hpp"
#include "gainsched/engine/training/fingerprint.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "gainsched/version.hpp"
#include "output.hpp"
#include "stop_notice.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

struct TrainOptions {
  std::string experiment;
  std::string controller;  // empty: the first controller with a training section
  std::string budget;      // empty: the training section as written
  std::optional<std::uint64_t> seed;
  std::size_t threads = 0;  // 0: every core
  std::string out;
  bool force = false;
  std::string resume;  // a folder holding checkpoint.json: continue that run there
};

std::string default_trainable(const Experiment& experiment) {
  for (const auto& spec : experiment.controllers()) {
    if (spec.training)
      return spec.name;
  }
  throw ConfigError(fmt::format("{}: no controller has a training section",
                                experiment.document().file().string()));
}

std::string format_duration(double seconds) {
  if (seconds < 60)
    return fmt::format("{:.1f} s", seconds);
  return fmt::format("{}m{:02}s", static_cast<int>(seconds / 60), static_cast<int>(seconds) % 60);
}

// No wall-clock column: the file of a resumed run is then byte for byte the uninterrupted one's
// (the timing is in summary.json).
void write_learning_curve(const fs::path& file, const std::vector<LearningCurvePoint>& curve) {
  std::string text = "batch,evaluations,best,batch_best,batch_median\n";
  for (const auto& p : curve) {
    text += fmt::format("{},{},{:.17g},{:.17g},{:.17g}\n", p.batch, p.evaluations, p.best,
                        p.batch_best, p.batch_median);
  }
  write_file_atomically(file, text);
}

// What a training needs before it starts, read on every rank.
struct Prepared {
  std::unique_ptr<Experiment> experiment;
  std::optional<TrainingCheckpoint> checkpoint;
  std::string controller;
  TrainingSpec spec;
  fs::path out;
  fs::path checkpoint_file;
  OutputClaim claim;  // rank 0's
};

// Why `folder` has nothing to resume, and what to do instead.
[[noreturn]] void refuse_nothing_to_resume(const fs::path& folder) {
  if (fs::exists(folder / "summary.json")) {
    throw ConfigError(
        fmt::format("the training in '{}' has finished (its results are there; a "
                    "finished run keeps no checkpoint): nothing to resume",
                    folder.string()));
  }
  throw ConfigError(fmt::format(
      "'{}' holds no checkpoint.json, so there is nothing to resume: the training there never "
      "reached its first checkpoint (checkpoint_every batches), or none was started there; start "
      "it again with --out {} --force",
      folder.string(), folder.string()));
}

Prepared prepare(const TrainOptions& options) {
  Prepared prepared;
  prepared.experiment = Experiment::load(options.experiment);
  const Experiment& experiment = *prepared.experiment;
  const bool root = distributed::is_root();
  std::optional<TrainingCheckpoint>& checkpoint = prepared.checkpoint;
  if (!options.resume.empty()) {
    const fs::path file = fs::path(options.resume) / "checkpoint.json";
    if (!fs::exists(file))
      refuse_nothing_to_resume(options.resume);
    if (root) {
      // Claimed before the checkpoint is read: another process may be resuming it too.
      prepared.claim = OutputClaim(options.resume);
      refuse_existing_outputs(options.resume, {}, false);
    }
    checkpoint = read_checkpoint(file);
  }
  // Resuming, what the command line leaves out is taken from the checkpoint, so `--resume DIR`
  // alone continues a run started with --controller, --budget or --seed.
  prepared.controller = !options.controller.empty() ? options.controller
                        : checkpoint                ? checkpoint->controller
                                                    : default_trainable(experiment);
  const std::string& controller = prepared.controller;
  const std::string budget_name = !options.budget.empty() || !checkpoint
                                      ? options.budget
                                      : checkpoint->spec.value("budget", std::string());
  TrainingSpec& spec = prepared.spec;
  spec = experiment.training(controller, budget_name);
  if (options.seed) {
    spec.seed = *options.seed;
  } else if (checkpoint) {
    spec.seed = checkpoint->spec.value("seed", spec.seed);
  }
  if (checkpoint) {
    check_checkpoint_matches(*checkpoint, experiment.name(), controller, spec);
    require_checkpoint_fingerprint(*checkpoint, experiment_fingerprint(experiment, controller));
  }
  prepared.out = checkpoint ? fs::path(options.resume)
                 : options.out.empty()
                     ? default_output_folder(experiment.name(),
                                             fmt::format("train-{}-seed{}", controller, spec.seed))
                     : fs::path(options.out);
  const fs::path& out = prepared.out;
  prepared.checkpoint_file = path_inside(out, "checkpoint.json");
  if (!checkpoint && root) {
    // Claimed before anything in it is looked at: two commands never both find it free.
    prepared.claim = OutputClaim(out);
    if (fs::exists(prepared.checkpoint_file)) {
      if (!options.force) {
        throw ConfigError(
            fmt::format("'{}' is the checkpoint of an unfinished run: continue it "
                        "with --resume {}, or pass --force to start again",
                        prepared.checkpoint_file.string(), out.string()));
      }
      // A stale checkpoint must not outlive the run that replaces it (--resume would find it).
      fs::remove(prepared.checkpoint_file);
    }
    refuse_existing_outputs(out, {"policy.json", "learning_curve.csv", "summary.json"},
                            options.force);
  }
  return prepared;
}

int train(const TrainOptions& options) {
  // Collective: an experiment, plugin or checkpoint that cannot be read on one rank ends every
  // rank here, with that rank's message printed by rank 0.
  Prepared prepared =
      distributed::collectively("loading the experiment", [&] { return prepare(options); });
  const auto& experiment = prepared.experiment;
  std::optional<TrainingCheckpoint>& checkpoint = prepared.checkpoint;
  const std::string& controller = prepared.controller;
  const TrainingSpec& spec = prepared.spec;
  const fs::path& out = prepared.out;
  const fs::path& checkpoint_file = prepared.checkpoint_file;
  const bool root = distributed::is_root();
  const OutputClaim claim = std::move(prepared.claim);
  // The files of a resumed run may exist already when it was killed while writing them at the
  // end; they are rewritten with the same contents.

  // Rank 0 alone prints and writes; the other ranks only evaluate.
  if (root) {
    std::fprintf(
        stderr, "%s\n",
        fmt::format("training '{}' with {} on {} ({} episode(s) per evaluation, budget {}, "
                    "seed {})",
                    controller, spec.optimizer, fmt::join(spec.scenarios, " + "), spec.episodes,
                    spec.evaluations == 0 ? std::string("set by the optimizer")
                                          : fmt::format("{} evaluations", spec.evaluations),
                    spec.seed)
            .c_str());
    if (distributed::size() > 1) {
      std::fprintf(stderr, "%s\n",
                   fmt::format("distributed over {} ranks", distributed::size()).c_str());
    }
  }
  if (checkpoint && root) {
    std::fprintf(stderr, "%s\n",
                 fmt::format("resuming from {} at batch {} ({} evaluation(s) done)",
                             checkpoint_file.string(), checkpoint->next_batch,
                             checkpoint->curve.empty() ? 0 : checkpoint->curve.back().evaluations)
                     .c_str());
  }
  double last_print = -1.0;
  const auto progress = [&](const LearningCurvePoint& p, std::size_t budget) {
    const bool last = budget != 0 && p.evaluations >= budget;
    if (p.seconds - last_print < 0.5 && !last && p.batch != 0)
      return;
    last_print = p.seconds;
    std::string remaining;
    if (budget != 0 && p.evaluations > 0) {
      remaining = fmt::format(
          ", ~{} left",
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
  if (root) {
    const std::string kept_nothing =
        spec.checkpoint_every > 0
            ? fmt::format(
                  "the training is unfinished and kept nothing: it was stopped before "
                  "its first checkpoint (one every {} batches); start it again with\n  "
                  "{}gainsched train {} --out {} --force",
                  spec.checkpoint_every, distributed::size() > 1 ? "mpirun -n N " : "",
                  options.experiment, out.string())
            : std::string(
                  "the training is unfinished and kept nothing (a training section "
                  "with checkpoint_every: N keeps a checkpoint every N batches)");
    if (spec.checkpoint_every == 0) {
      print_when_stopped(kept_nothing);
    } else {
      // The checkpoint is pointed to only once it exists.
      print_when_stopped(
          fmt::format("the training is unfinished; its last checkpoint (one every {} "
                      "batches) is {}: continue it with\n  {}gainsched train {} --resume {}",
                      spec.checkpoint_every, checkpoint_file.string(),
                      distributed::size() > 1 ? "mpirun -n N " : "", options.experiment,
                      out.string()),
          checkpoint_file, kept_nothing);
    }
  }
  TrainingRunOptions run;
  run.threads = options.threads;
  run.progress = progress;
  run.checkpoint_file = checkpoint_file;
  run.resume_from = std::move(checkpoint);
  run.warning = [](const std::string& message) {
    std::fprintf(stderr, "warning: %s\n", message.c_str());
  };
  const TrainingOutcome outcome = gs::train(*experiment, controller, spec, run);

  // Collective, so that a rank 0 that cannot write ends with its error rather than an abort.
  distributed::collectively("writing the results", [&] {
    if (!root)
      return;
    auto policy = experiment->create_controller(controller);
    policy->set_parameters(outcome.best);
    nlohmann::json saved = policy->save();
    nlohmann::json about = policy_record(*experiment, controller, *policy);
    about.update(nlohmann::json{{"optimizer", spec.optimizer},
                                {"budget", spec.budget},
                                {"seed", spec.seed},
                                {"best_cost", outcome.best_cost},
                                {"evaluations", outcome.evaluations},
                                {"gainsched_version", kVersion}});
    saved["gainsched"] = about;
    write_file_atomically(path_inside(out, "policy.json"), saved.dump(1) + "\n");
    write_learning_curve(path_inside(out, "learning_curve.csv"), outcome.curve);
    nlohmann::json summary = about;
    summary.erase("fingerprint");  // the policy's record; the summary says what happened
    summary.erase("parameters");
    summary["scenarios"] = spec.scenarios;
    summary["episodes"] = spec.episodes;
    summary["failed_evaluations"] = outcome.failures;
    if (outcome.violating)
      summary["violating_evaluations"] = to_json(*outcome.violating);
    if (spec.constraint_penalty)
      summary["constraint_penalty"] = training_fingerprint(spec)["constraint_penalty"];
    summary["threads"] = outcome.threads;
    summary["wall_seconds"] = outcome.seconds;
    if (distributed::size() > 1)
      summary["ranks"] = distributed::size();
    if (outcome.resumed_at_batch)
      summary["resumed_at_batch"] = *outcome.resumed_at_batch;
    if (outcome.cloning)
      summary["cloning"] = to_json(*outcome.cloning);
    summary["experiment_file"] = fs::absolute(options.experiment).string();
    write_file_atomically(path_inside(out, "summary.json"), summary.dump(2) + "\n");
    // Deleted only now that the results are in place: a folder with a checkpoint is an unfinished
    // run, one without is a finished one. A kill before this line leaves a checkpoint whose resume
    // rewrites the same results.
    std::error_code ignored;
    fs::remove(checkpoint_file, ignored);
    // A kill while a checkpoint was being written leaves write_file_atomically's temporary
    // (.checkpoint.json.tmp.<pid>, never a whole checkpoint) behind; a finished run needs none.
    remove_stale_temporaries(out);
  });
  stop_printing_when_stopped();
  if (!root)
    return 0;

  const std::string where =
      distributed::size() > 1
          ? fmt::format("{} ranks x {} thread(s)", distributed::size(), outcome.threads)
          : fmt::format("{} thread(s)", outcome.threads);
  std::printf(
      "%s\n",
      fmt::format("{}: best cost {:.10g} after {} evaluations in {} ({}{})", controller,
                  outcome.best_cost, outcome.evaluations, format_duration(outcome.seconds), where,
                  outcome.failures ? fmt::format(", {} failed evaluations", outcome.failures)
                                   : std::string())
          .c_str());
  if (outcome.violating)
    std::printf("%s\n", describe_violating(*outcome.violating, outcome.evaluations).c_str());
  if (outcome.cloning)
    std::printf("%s\n", describe(*outcome.cloning).c_str());
  std::printf("results in %s (policy.json, learning_curve.csv, summary.json)\n",
              out.string().c_str());
  return 0;
}

}  // namespace

void register_train(CommandRegistry& commands) {
  const auto options = std::make_shared<TrainOptions>();
  CLI::App& command = commands.add(
      "train", "Tune a controller with its optimizer; write policy.json and learning_curve.csv",
      [options] { return train(*options); }, Distribution::ranks);
  command.add_option("experiment", options->experiment, "Experiment file (YAML)")->required();
  command.add_option("--controller", options->controller, "Controller to train");
  command.add_option("--budget", options->budget, "Named budget of its training section");
  command.add_option("--seed", options->seed, "Seed of the run")
      ->check(whole_number(0, kAnySeed, "a seed"));
  add_training_options(command, options->threads, options->out, options->force, options->resume,
                       "Continue the interrupted run in this folder from its checkpoint.json");
}

}  // namespace gs::cli
