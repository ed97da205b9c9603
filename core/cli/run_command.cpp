#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "command_options.hpp"
#include "commands.hpp"
#include "gainsched/engine/distributed/distributed.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/engine/training/fingerprint.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "output.hpp"
#include "setpoint_check.hpp"
#include "stop_notice.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

struct RunOptions {
  std::string experiment;
  std::string budget;  // empty: none, or the started study's when resuming
  std::optional<std::size_t> seeds;
  std::size_t threads = 0;
  std::string out;
  bool force = false;
  std::string resume;  // a folder holding progress/plan.json: continue that study there
  bool no_setpoint_check = false;
};

nlohmann::json read_json(const fs::path& file) {
  const std::string text = read_file(file);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(fmt::format("'{}' is not a study plan: {}", file.string(), e.what()));
  }
}

// What the command line leaves out is taken from the study as it was started, and what it gives
// must agree with it: a resume never mixes two studies.
void continue_plan(StudyPlan& plan, const fs::path& plan_file, const RunOptions& options,
                   const Experiment& experiment) {
  const nlohmann::json started = read_json(plan_file);
  require_same_fingerprint(
      experiment_fingerprint(experiment),
      started.is_object() ? started.value("fingerprint", nlohmann::json()) : nlohmann::json(),
      fmt::format("the study in '{}'", options.resume),
      "resume it with the experiment file as it was, or start the study "
      "again (--out, --force)");
  try {
    if (!options.seeds)
      plan.seeds = started.at("seeds").get<std::size_t>();
    if (options.budget.empty())
      plan.budget = started.at("budget").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(fmt::format("'{}' is not a study plan: {}", plan_file.string(), e.what()));
  }
  std::string differences;
  const nlohmann::json now = to_json(plan);
  for (const auto& [key, value] : now.items()) {
    const nlohmann::json before = started.value(key, nlohmann::json());
    if (value != before) {
      differences += fmt::format("{}{} {} (started with {})", differences.empty() ? "" : ", ", key,
                                 value.dump(), before.dump());
    }
  }
  if (!differences.empty()) {
    throw ConfigError(fmt::format("the study in '{}' was started with another plan: {}",
                                  options.resume, differences));
  }
}

// ConfigError when a trained controller has no budget called plan.budget.
void check_budget(const Experiment& experiment, const StudyPlan& plan) {
  for (const auto& name : plan.controllers) {
    if (experiment.controller_spec(name).training)
      experiment.training(name, plan.budget);
  }
}

int run(const RunOptions& options) {
  // Every rank loads the experiment (collectively: one that fails to load on one rank ends them
  // all) and takes part in every training; rank 0 alone prints and writes.
  const bool root = distributed::is_root();
  const auto experiment = distributed::collectively(
      "loading the experiment", [&] { return Experiment::load(options.experiment); });
  StudyPlan plan;
  fs::path out;
  const bool resuming = !options.resume.empty();
  distributed::collectively("reading the run section", [&] {
    const auto section = experiment->document().find("run");
    if (!section) {
      throw ConfigError(
          fmt::format("{}: the experiment has no run section (which controllers, "
                      "test scenarios, seeds and reps to compare)",
                      options.experiment));
    }
    plan = parse_study_plan(*section, *experiment);
    if (options.seeds) {
      plan.seeds = *options.seeds;
      check_study_limits(plan, fmt::format("--seeds {}", plan.seeds));
    }
    plan.budget = options.budget;
    // A misspelt budget is refused before the output folder is claimed (or created).
    check_budget(*experiment, plan);
    out = resuming              ? fs::path(options.resume)
          : options.out.empty() ? default_output_folder(experiment->name(),
                                                        options.budget.empty()
                                                            ? std::string("run")
                                                            : fmt::format("run-{}", options.budget))
                                : fs::path(options.out);
  });

  // The output folder is rank 0's alone (the other ranks may not see it, and must not race with
  // it writing the plan): it checks the folder, takes a resumed study's seeds and budget, and
  // hands them to the others.
  OutputClaim claim;
  distributed::collectively("preparing the output folder", [&] {
    if (!root)
      return;
    const fs::path plan_file = path_inside(out, "progress/plan.json");
    if (resuming && !fs::exists(plan_file)) {
      throw ConfigError(
          fmt::format("'{}' holds no unfinished study (no {}): nothing to resume{}", options.resume,
                      plan_file.string(),
                      fs::exists(out / "summary.json") ? " (the study there has finished)" : ""));
    }
    // Claimed before anything in it is looked at: two commands never both find it free.
    claim = OutputClaim(out);
    if (resuming) {
      refuse_existing_outputs(out, {}, false);
      continue_plan(plan, plan_file, options, *experiment);
    } else {
      if (fs::exists(plan_file) && !options.force) {
        throw ConfigError(
            fmt::format("'{}' holds an unfinished run: continue it with --resume {}, or pass "
                        "--force to start again",
                        out.string(), out.string()));
      }
      refuse_existing_outputs(out,
                              {"summary.json", "summary.md", "learning_curves.csv", "policies",
                               "trajectories", "metrics", "plots", "experiment.yaml"},
                              options.force);
    }
  });
  std::string started = nlohmann::json{{"seeds", plan.seeds}, {"budget", plan.budget}}.dump();
  distributed::broadcast(started);
  plan.seeds = nlohmann::json::parse(started).at("seeds").get<std::size_t>();
  plan.budget = nlohmann::json::parse(started).at("budget").get<std::string>();

  distributed::collectively("starting the study", [&] {
    check_budget(*experiment, plan);  // a resumed study's, from its plan
    if (root && !resuming) {
      // A stale progress folder must not outlive the study that replaces it.
      fs::remove_all(path_inside(out, "progress"));
      nlohmann::json plan_record = to_json(plan);
      plan_record["fingerprint"] = experiment_fingerprint(*experiment);
      write_file_atomically(path_inside(out, "progress/plan.json"), plan_record.dump(1) + "\n");
    }
  });

  const auto log = [root](const std::string& line) {
    if (root)
      std::fprintf(stderr, "%s\n", line.c_str());
  };
  log(fmt::format("{}: {} controller(s), {} seed(s), {} test scenario(s) x {} rollout(s){}{}",
                  experiment->name(), plan.controllers.size(), plan.seeds,
                  plan.test_scenarios.size(), plan.reps,
                  plan.budget.empty() ? std::string() : fmt::format(", budget '{}'", plan.budget),
                  resuming ? fmt::format(", resuming {}", out.string()) : std::string()));
  if (root) {  // the scenarios the comparison is judged on
    std::vector<const Scenario*> tested;
    for (const auto& name : plan.test_scenarios)
      tested.push_back(&experiment->scenario(name));
    warn_unreachable_setpoints(*experiment, tested, "", options.no_setpoint_check);
  }
  if (root) {
    print_when_stopped(fmt::format(
        "the study is unfinished; the trainings it finished, and the last checkpoints of those "
        "it was running (training sections with checkpoint_every), are kept in {}: continue it "
        "with\n  {}gainsched run {} --resume {}{}",
        (out / "progress").string(), distributed::job_size() > 1 ? "mpirun -n N " : "",
        options.experiment, out.string(),
        distributed::job_size() > 1 ? "\n(on any number of ranks; when a rank dies, mpirun stops "
                                      "the others with SIGTERM and says above which one it was)"
                                    : ""));
  }
  StudyRunOptions run;
  run.threads = options.threads;
  run.log = log;
  run.progress_dir = path_inside(out, "progress");
  run.resume = resuming;
  const StudyResult result = run_study(*experiment, plan, run);
  distributed::collectively("writing the results", [&] {
    if (root) {
      write_study(*experiment, result, out, log);
      // Only now that the results are in place: a folder with progress/ is an unfinished study.
      fs::remove_all(out / "progress");
    }
  });
  stop_printing_when_stopped();
  if (!root)
    return 0;

  std::FILE* table = std::fopen((out / "summary.md").c_str(), "r");
  if (table) {
    char line[4096];
    while (std::fgets(line, sizeof line, table)) {
      if (line[0] == '|')
        std::fputs(line, stdout);
      if (std::string(line).rfind("Training:", 0) == 0)
        break;
    }
    std::fclose(table);
  }
  std::printf("results in %s (summary.md, summary.json, plots/, trajectories/, policies/)\n",
              out.string().c_str());
  return 0;
}

}  // namespace

void register_run(CommandRegistry& commands) {
  const auto options = std::make_shared<RunOptions>();
  CLI::App& command = commands.add(
      "run",
      "Train every controller for every seed, evaluate them on the test scenarios, and "
      "write the comparison (tables, CSV, plots)",
      [options] { return run(*options); }, Distribution::ranks);
  command.add_option("experiment", options->experiment, "Experiment file (YAML)")->required();
  command.add_option("--budget", options->budget, "Named budget of the training sections");
  command
      .add_option("--seeds", options->seeds,
                  fmt::format("Training seeds per controller (at most {})", limits::seeds))
      ->check(whole_number(1, limits::seeds, "a number of seeds (limits::seeds)"));
  add_training_options(command, options->threads, options->out, options->force, options->resume,
                       "Continue the interrupted study in this folder from its progress/");
  add_setpoint_check_flag(command, options->no_setpoint_check);
}

}  // namespace gs::cli
