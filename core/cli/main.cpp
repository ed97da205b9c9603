#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include "analyze_command.hpp"
#include "commands.hpp"
#include "design_command.hpp"
#include "gainsched/config.hpp"
#include "gainsched/crash_report.hpp"
#include "gainsched/engine/distributed/distributed.hpp"
#include "gainsched/engine/training/thread_pool.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/version.hpp"
#include "stop_notice.hpp"

namespace {

// Prints `error` (rank 0 alone, unless another rank fails on its own) and returns its status. In
// a distributed run, an error the other ranks do not know of may leave them waiting in a
// collective step forever: that one ends the whole job.
int report(const std::exception_ptr& error) {
  namespace distributed = gs::distributed;
  const int status = distributed::exit_status(error);
  std::string message;
  try {
    std::rethrow_exception(error);
  } catch (const distributed::PeerFailure&) {
    return status;  // rank 0 prints the failure
  } catch (const std::exception& e) {
    message = e.what();
  } catch (...) {
    // Every plugin call turns these into a PluginFailure naming the plugin; one reaching here
    // was thrown by code that is not a plugin's.
    message = "a non-standard exception (not derived from std::exception) reached the top level";
  }
  if (distributed::job_size() == 1) {
    std::fprintf(stderr, "error: %s\n", message.c_str());
    return status;
  }
  const std::string text =
      distributed::is_job_root()
          ? fmt::format("error: {}", message)
          : fmt::format("error: {}: {}", distributed::describe_rank(distributed::rank()), message);
  if (!distributed::peers_informed())
    distributed::abort_job(text, status);
  std::fprintf(stderr, "%s\n", text.c_str());
  return status;
}

// A whole number in [low, high], written in digits: CLI11's own range checks print their bound
// as a 309-digit double and its conversion saturates at 2^64 - 1 instead of refusing.
CLI::Validator whole_number(std::uint64_t low, std::uint64_t high, const std::string& meaning) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const bool digits =
            !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        errno = 0;
        const unsigned long long value = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
        if (!digits || errno == ERANGE || value < low || value > high) {
          return fmt::format("{} is not {}: expected a whole number from {} to {}", text, meaning,
                             low, high);
        }
        return std::string();
      },
      fmt::format("{}..{}", low, high));
}

// A folder option given as "", which would otherwise silently mean the default one.
const CLI::Validator kFolder(
    [](std::string& text) -> std::string {
      return text.empty() ? std::string(
                                "an empty folder name: give a folder, or leave the "
                                "option out for the default")
                          : std::string();
    },
    "FOLDER");

constexpr std::uint64_t kAnySeed = std::numeric_limits<std::uint64_t>::max();

// "unknown command 'frobnicate'" (CLI11 says only that a subcommand is required), with the
// nearest command when one is close; empty when argv's first word is no such mistake.
std::string unknown_command(int argc, char** argv, const CLI::App& app) {
  if (argc < 2 || argv[1][0] == '-')
    return "";
  std::vector<std::string> names;
  for (const auto* command : app.get_subcommands({}))
    names.push_back(command->get_name());
  for (const auto& name : names) {
    if (name == argv[1])
      return "";
  }
  const std::string nearest = gs::nearest_name(argv[1], names);
  return fmt::format("unknown command '{}'{}; the commands are {} (gainsched --help says more)",
                     argv[1], nearest.empty() ? "" : fmt::format(" (did you mean '{}'?)", nearest),
                     fmt::join(names, ", "));
}

// --threads, --out and --force of the commands that train, and --resume, which continues a run
// in its own folder and so takes neither --out nor --force.
void add_training_options(CLI::App& command, std::size_t& threads, std::string& out, bool& force,
                          std::string& resume, const std::string& resume_help) {
  command
      .add_option(
          "--threads", threads,
          fmt::format("Worker threads (0: every core; at most {})", gs::ThreadPool::kMaxThreads))
      ->check(whole_number(0, gs::ThreadPool::kMaxThreads, "a thread count"));
  auto* out_option = command.add_option("--out", out, "Output folder")->check(kFolder);
  auto* force_option = command.add_flag("--force", force, "Overwrite existing results");
  command.add_option("--resume", resume, resume_help)
      ->check(kFolder)
      ->excludes(out_option)
      ->excludes(force_option);
}

// --controller, --schedule-on, --grid and --at: what `design` and `analyze operating-points`
// solve for (required by `design`; `analyze` checks them only for operating-points).
void add_design_request_options(CLI::App& command, gs::cli::DesignOptions& options, bool required) {
  auto* controller = command.add_option(
      "--controller", options.controller,
      "Controller whose loops give the pairing and PID conventions (operating-points, design)");
  auto* schedule = command.add_option("--schedule-on", options.schedule_on,
                                      "Controlled variable the table is scheduled on");
  auto* grid = command.add_option("--grid", options.grid,
                                  "Values of the scheduled setpoint: LO:HI:N or v1,v2,...");
  command.add_option("--at", options.at,
                     "Setpoint of another controlled variable, VAR=VALUE (repeatable)");
  if (required) {
    controller->required();
    schedule->required();
    grid->required();
  }
}

}  // namespace

int main(int argc, char** argv) {
  // First, so that a plugin crashing at any point (even while MPI starts) is named.
  gs::install_crash_report();
  gs::cli::remove_temporary_folders_when_stopped();
  const gs::distributed::Session session(argc, argv);
  CLI::App app{"gainsched: gain scheduling and control-informed reinforcement learning"};
  app.set_version_flag("--version", std::string("gainsched ") + gs::kVersion);
  app.require_subcommand(1);

  gs::cli::SimulateOptions simulate;
  auto* simulate_cmd = app.add_subcommand(
      "simulate", "Run one controller through one scenario; write trajectory.csv and summary.json");
  simulate_cmd->add_option("experiment", simulate.experiment, "Experiment file (YAML)")->required();
  simulate_cmd->add_option("--controller", simulate.controller, "Controller to run");
  simulate_cmd->add_option("--scenario", simulate.scenario, "Scenario to run");
  simulate_cmd->add_option("--noise", simulate.noise, "Measurement noise")
      ->check(CLI::IsMember({"on", "off"}));
  simulate_cmd->add_option("--seed", simulate.seed, "Seed of the noise")
      ->check(whole_number(0, kAnySeed, "a seed"));
  simulate_cmd->add_option("--out", simulate.out, "Output folder")->check(kFolder);
  simulate_cmd->add_flag("--force", simulate.force, "Overwrite existing results");
  simulate_cmd->add_flag("--plot", simulate.plot, "Also draw plots/ with gnuplot, as run does");

  gs::cli::TrainOptions train;
  auto* train_cmd = app.add_subcommand(
      "train", "Tune a controller with its optimizer; write policy.json and learning_curve.csv");
  train_cmd->add_option("experiment", train.experiment, "Experiment file (YAML)")->required();
  train_cmd->add_option("--controller", train.controller, "Controller to train");
  train_cmd->add_option("--budget", train.budget, "Named budget of its training section");
  train_cmd->add_option("--seed", train.seed, "Seed of the run")
      ->check(whole_number(0, kAnySeed, "a seed"));
  add_training_options(*train_cmd, train.threads, train.out, train.force, train.resume,
                       "Continue the interrupted run in this folder from its checkpoint.json");

  gs::cli::EvaluateOptions evaluate;
  auto* evaluate_cmd = app.add_subcommand(
      "evaluate", "Reward of a controller (or a trained policy) over repeated noisy rollouts");
  evaluate_cmd->add_option("experiment", evaluate.experiment, "Experiment file (YAML)")->required();
  evaluate_cmd->add_option("--controller", evaluate.controller, "Controller to evaluate")
      ->required();
  evaluate_cmd->add_option("--policy", evaluate.policy, "Parameters to load (policy.json)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            return text.empty() ? std::string("an empty file name: give a policy.json") : "";
          },
          "FILE"));
  evaluate_cmd->add_flag("--allow-foreign-policy", evaluate.allow_foreign_policy,
                         "Use a policy trained for another controller or experiment (with a "
                         "warning) instead of refusing it");
  evaluate_cmd->add_option("--scenario", evaluate.scenario, "Scenario to run");
  evaluate_cmd
      ->add_option(
          "--reps", evaluate.reps,
          fmt::format("Rollouts (default: run.reps, else 10; at most {})", gs::limits::reps))
      ->check(whole_number(1, gs::limits::reps, "a number of rollouts (limits::reps)"));
  evaluate_cmd->add_option("--noise", evaluate.noise, "Measurement noise")
      ->check(CLI::IsMember({"on", "off"}));
  evaluate_cmd
      ->add_option("--seed", evaluate.seed, "Seed of the rollouts (default: run.seed, else 0)")
      ->check(whole_number(0, kAnySeed, "a seed"));
  evaluate_cmd->add_option("--out", evaluate.out, "Output folder")->check(kFolder);
  evaluate_cmd->add_flag("--force", evaluate.force, "Overwrite existing results");
  evaluate_cmd->add_flag("--plot", evaluate.plot,
                         "Also draw plots/ of the first rollout with gnuplot, as run does");

  gs::cli::RunOptions run;
  auto* run_cmd = app.add_subcommand(
      "run",
      "Train every controller for every seed, evaluate them on the test scenarios, and "
      "write the comparison (tables, CSV, plots)");
  run_cmd->add_option("experiment", run.experiment, "Experiment file (YAML)")->required();
  run_cmd->add_option("--budget", run.budget, "Named budget of the training sections");
  run_cmd
      ->add_option("--seeds", run.seeds,
                   fmt::format("Training seeds per controller (at most {})", gs::limits::seeds))
      ->check(whole_number(1, gs::limits::seeds, "a number of seeds (limits::seeds)"));
  add_training_options(*run_cmd, run.threads, run.out, run.force, run.resume,
                       "Continue the interrupted study in this folder from its progress/");

  gs::cli::AnalyzeOptions analyze;
  auto* analyze_cmd = app.add_subcommand(
      "analyze",
      "Steady states over a grid of inputs, the gain matrix and RGA of the plant, the operating "
      "points of a gain schedule, or the optimal bound of a scenario");
  analyze_cmd
      ->add_option("analysis", analyze.what, "steady-state, rga, operating-points or optimal")
      ->required()
      ->check(CLI::IsMember({"steady-state", "rga", "operating-points", "optimal"}));
  analyze_cmd->add_option("experiment", analyze.experiment, "Experiment file (YAML)")->required();
  analyze_cmd->add_option("--out", analyze.out, "Output folder")->check(kFolder);
  analyze_cmd->add_flag("--force", analyze.force, "Overwrite existing results");
  analyze_cmd->add_option("--scenario", analyze.scenario,
                          "optimal: the scenario (default: the simulate section's)");
  gs::cli::DesignOptions operating_points;
  add_design_request_options(*analyze_cmd, operating_points, false);

  gs::cli::DesignOptions design;
  auto* design_cmd = app.add_subcommand(
      "design",
      "Design a gain_table controller from the model: operating points, local models, tuning "
      "rule, closed-loop checks");
  design_cmd->add_option("experiment", design.experiment, "Experiment file (YAML)")->required();
  add_design_request_options(*design_cmd, design, true);
  design_cmd->add_option("--rule", design.rule, "Tuning rule (default simc-pi)")
      ->check(CLI::IsMember({"simc-pi", "simc-pid", "imc-pi", "imc-pid"}));
  design_cmd->add_option("--tau-c", design.tau_c,
                         "Closed-loop time constant (lambda) of every loop (default: its theta)");
  design_cmd
      ->add_option("--response", design.response,
                   "Fit the models to the linear model's or the nonlinear plant's step response")
      ->check(CLI::IsMember({"linear", "nonlinear"}));
  design_cmd->add_option("--optimise", design.optimise,
                         "Then tune each point's gains with this optimizer plugin on the point's "
                         "closed-loop check, from the rule's gains");
  design_cmd->add_option("--optimise-settings", design.optimise_settings,
                         "The optimizer's settings, YAML (default {})");
  design_cmd
      ->add_option("--optimise-evaluations", design.optimise_evaluations,
                   "Evaluations at each point (default 200)")
      ->check(whole_number(1, gs::limits::training_evaluations,
                           "a number of evaluations (limits::training_evaluations)"));
  design_cmd
      ->add_option("--optimise-seed", design.optimise_seed,
                   "Seed of the local optimisation (default 0)")
      ->check(whole_number(0, kAnySeed, "a seed"));
  design_cmd->add_option("--name", design.name,
                         "Name of the written controller (default designed_<rule>)");
  design_cmd->add_option("--out", design.out, "Output folder")->check(kFolder);
  design_cmd->add_flag("--force", design.force, "Overwrite existing results");

  std::string validate_file;
  auto* validate_cmd =
      app.add_subcommand("validate", "Check an experiment file without running it");
  validate_cmd->add_option("experiment", validate_file, "Experiment file (YAML)")->required();

  auto* plugins_cmd = app.add_subcommand("plugins", "List every plugin found, and where");

  if (const std::string mistake = unknown_command(argc, argv, app); !mistake.empty()) {
    if (gs::distributed::is_root())
      std::fprintf(stderr, "error: %s\n", mistake.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Every rank parses the same line; one says what is wrong with it.
    if (!gs::distributed::is_root())
      return e.get_exit_code() == 0 ? 0 : 2;
    return app.exit(e) == 0 ? 0 : 2;
  }

  if (gs::distributed::size() > 1 && !*train_cmd && !*run_cmd) {
    // Each rank would write the same files: only the commands that split their work run here.
    if (gs::distributed::is_root()) {
      std::fprintf(stderr,
                   "error: only 'train' and 'run' run distributed; start '%s' without "
                   "mpirun (or with -n 1)\n",
                   app.get_subcommands().front()->get_name().c_str());
    }
    return 2;
  }

  try {
    if (*simulate_cmd)
      return gs::cli::simulate(simulate);
    if (*run_cmd)
      return gs::cli::run(run);
    if (*train_cmd)
      return gs::cli::train(train);
    if (*evaluate_cmd)
      return gs::cli::evaluate(evaluate);
    if (*analyze_cmd && analyze.what == "operating-points") {
      operating_points.experiment = analyze.experiment;
      operating_points.out = analyze.out;
      operating_points.force = analyze.force;
      return gs::cli::analyze_operating_points(operating_points);
    }
    if (*analyze_cmd)
      return gs::cli::analyze(analyze);
    if (*design_cmd)
      return gs::cli::design(design);
    if (*validate_cmd)
      return gs::cli::validate(validate_file);
    if (*plugins_cmd)
      return gs::cli::list_plugins();
  } catch (...) {
    return report(std::current_exception());
  }
  return 2;
}
