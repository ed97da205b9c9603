#include "design_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "command_options.hpp"
#include "commands.hpp"
#include "gainsched/engine/design/design_arguments.hpp"
#include "gainsched/engine/design/design_report.hpp"
#include "gainsched/engine/design/gain_schedule_design.hpp"
#include "gainsched/engine/design/linear_analysis.hpp"
#include "gainsched/engine/design/tuning_rules.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/experiment/identifier.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"
#include "output.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

void report_problem(const Plant& plant, const design::OperatingPointSetup& setup,
                    const design::OperatingPoint& point, const std::string& problem) {
  std::fprintf(stderr, "warning: %s = %s: %s\n",
               plant.states()[setup.problem.controlled[setup.scheduled]].name.c_str(),
               fmt::format("{:g}", point.targets[setup.scheduled]).c_str(), problem.c_str());
}

void report_unfound(const Plant& plant, const design::OperatingPointSetup& setup,
                    const std::vector<design::OperatingPoint>& points) {
  for (const auto& point : points) {
    if (!point.found())
      report_problem(plant, setup, point, point.problem);
  }
}

}  // namespace

int analyze_operating_points(const DesignOptions& given) {
  const auto experiment = Experiment::load(given.experiment);
  DesignOptions options = given;
  static_cast<design::DesignArguments&>(options) =
      design::complete_operating_points_arguments(*experiment, given);
  const design::DesignRequest request = design::design_request(options);
  const fs::path out = options.out.empty()
                           ? default_output_folder(experiment->name(), "analyze-operating-points")
                           : fs::path(options.out);
  const OutputClaim claim = prepare_output(
      out, {"operating_points.csv", "operating_points.gp", "operating_points.png"}, options.force);
  const Plant& plant = experiment->plant();
  const design::OperatingPointSetup setup = design::operating_point_setup(*experiment, request);
  const auto points = design::continue_operating_points(
      plant, setup.problem, setup.base_targets, setup.scheduled, request.grid, setup.start, {});
  const std::string figure_problem = design::write_operating_points(plant, setup, points, out);
  if (!figure_problem.empty())
    std::fprintf(stderr, "warning: %s\n", figure_problem.c_str());
  std::size_t found = 0;
  for (const auto& point : points)
    found += point.found() ? 1 : 0;
  report_unfound(plant, setup, points);
  std::printf("%s\n", fmt::format("{} of {} operating points found on plant '{}'{}", found,
                                  points.size(), experiment->plant_plugin(),
                                  found == 0 ? " (no figure: nothing to draw)" : "")
                          .c_str());
  std::printf("results in %s\n", out.string().c_str());
  // Like a failed check: the analysis ran, and found nothing the grid asked for.
  return found == 0 ? 1 : 0;
}

namespace {

/// A printable form of a command-line value: control characters and bytes that are not ASCII
/// as \xNN.
std::string printable(const std::string& text) {
  std::string s;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    s += byte < 0x20 || byte >= 0x7F ? fmt::format("\\x{:02x}", byte) : std::string(1, c);
  }
  return s;
}

// --into EXP --as NAME: NAME becomes the written experiment's name and file name, next to the
// design's own files, and EXP must not have a controller of the table's name (the comparison
// includes EXP's controllers and the table).
void check_comparison(const Experiment& into, const std::string& as, const std::string& table) {
  if (const std::string problem = identifier_problem(as); !problem.empty()) {
    throw ConfigError(fmt::format("--as '{}': the experiment name {}", printable(as), problem));
  }
  if (as == "controller" || as == "experiment") {
    throw ConfigError(fmt::format(
        "--as {}: {}.yaml is a file of the design itself; give the comparison another name", as,
        as));
  }
  for (const auto& controller : into.controllers()) {
    if (controller.name == table) {
      throw ConfigError(fmt::format(
          "--into: experiment '{}' already has a controller named '{}'; give the designed table "
          "another name (--name)",
          into.name(), table));
    }
  }
}

// An experiment that includes `into` and the design's controller.yaml (the table as a fragment)
// and, when `into` says which controllers `run` compares, adds the table to them.
std::string comparison_experiment(const Experiment& into, const std::string& into_file,
                                  const std::string& as, const std::string& table,
                                  const std::string& header, const fs::path& out) {
  const fs::path base = fs::relative(fs::absolute(into_file), fs::absolute(out));
  std::string text = fmt::format("{}include: [{}, controller.yaml]\nname: {}\n", header,
                                 base.generic_string(), as);
  std::vector<std::string> compared;
  if (const auto run = into.document().find("run"); run && run->is_map()) {
    if (const auto controllers = run->find("controllers");
        controllers && controllers->is_sequence()) {
      for (std::size_t i = 0; i < controllers->size(); ++i)
        compared.push_back(controllers->at(i).as_string());
      compared.push_back(table);
      text += fmt::format("run: {{controllers: [{}]}}\n", fmt::join(compared, ", "));
    }
  }
  return text;
}

// --plot: bode.png and step_responses.png of every breakpoint's loops.
void plot_linear_analysis(const Experiment& experiment, const design::GainScheduleDesign& result,
                          const fs::path& out) {
  std::vector<std::string> labels;
  std::vector<std::vector<design::LoopLinearAnalysis>> curves;
  for (const auto& designed : result.points) {
    if (!designed.usable())
      continue;
    labels.push_back(fmt::format("{} = {:g}", result.request.schedule_on,
                                 designed.point.targets[result.setup.scheduled]));
    curves.push_back(design::analyse_designed_point(experiment, result, designed));
  }
  std::string problem;
  design::write_linear_plots(labels, curves, std::string(experiment.plant().time_unit()), out,
                             problem);
  if (!problem.empty())
    std::fprintf(stderr, "warning: %s\n", problem.c_str());
}

int design(const DesignOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const design::DesignRequest request = design::design_request(options);
  design::check_table_name(*experiment, options, request);
  const fs::path out = options.out.empty() ? default_output_folder(experiment->name(),
                                                                   "design-" + request.table_name)
                                           : fs::path(options.out);
  std::unique_ptr<Experiment> into;
  if (!options.into.empty()) {
    into = Experiment::load(options.into);
    check_comparison(*into, options.as, request.table_name);
  }
  // With --plot, also the linear analysis' figures (linear_analysis.hpp).
  const OutputClaim claim =
      options.plot ? prepare_output(out,
                                    {"controller.yaml", "experiment.yaml", "operating_points.csv",
                                     "local_designs.csv", "report.json", "margins.csv", "bode.gp",
                                     "bode.png", "step_responses.gp", "step_responses.png"},
                                    options.force)
                   : prepare_output(out,
                                    {"controller.yaml", "experiment.yaml", "operating_points.csv",
                                     "local_designs.csv", "report.json", "margins.csv"},
                                    options.force);
  const std::string comparison_file = options.as + ".yaml";
  if (into)
    refuse_existing_outputs(out, {comparison_file.c_str()}, options.force);
  const std::string header = design::designed_table_header(options.experiment, options, request);
  const design::GainScheduleDesign result =
      design::design_into_folder(*experiment, options.experiment, request, header, out);
  const Plant& plant = experiment->plant();
  if (into) {
    write_file_atomically(
        path_inside(out, comparison_file),
        comparison_experiment(*into, options.into, options.as, request.table_name, header, out));
  }
  for (const auto& designed : result.points) {
    if (!designed.usable())
      report_problem(plant, result.setup, designed.point, designed.problem);
  }
  for (const auto& warning : result.constraint_warnings)
    std::fprintf(stderr, "warning: %s\n", warning.c_str());
  if (options.plot)
    plot_linear_analysis(*experiment, result, out);

  std::printf("%s\n",
              fmt::format("gain table '{}' ({}) on {}: {} breakpoint(s) of {}", request.table_name,
                          design::to_string(request.rule), request.schedule_on,
                          result.breakpoints.size(), request.grid.size())
                  .c_str());
  bool noted = false;
  for (const auto& designed : result.points) {
    if (!designed.usable())
      continue;
    for (const auto& loop : designed.loops) {
      noted = noted || !loop.note.empty();
      std::printf("%s\n",
                  fmt::format("  {} = {:<6g} {} <- {}: {} K = {:.4g}, tau = {:.4g}, theta = "
                              "{:.4g}: kp = {:.4g}, tau_i = {:.4g}, tau_d = {:.4g}{}",
                              request.schedule_on, designed.point.targets[result.setup.scheduled],
                              loop.measured, loop.input, design::to_string(loop.model.kind),
                              loop.model.gain, loop.model.time_constant, loop.model.dead_time,
                              loop.written.kp, loop.written.tau_i, loop.written.tau_d,
                              loop.note.empty() ? "" : " *")
                      .c_str());
    }
  }
  for (const auto& designed : result.points) {
    if (!std::isnan(designed.optimised_cost)) {
      std::printf("%s\n",
                  fmt::format("  {} = {:<6g} {}: check cost {:.6g} -> {:.6g}", request.schedule_on,
                              designed.point.targets[result.setup.scheduled], designed.rule,
                              designed.rule_cost, designed.optimised_cost)
                      .c_str());
    }
  }
  if (noted)
    std::printf("* see the note in local_designs.csv (bounds widened, rule failures)\n");
  for (const auto& designed : result.points) {
    if (designed.usable() && designed.verdict != design::Verdict::passed) {
      std::printf("%s\n", fmt::format("  {} = {:<6g} {}: {}", request.schedule_on,
                                      designed.point.targets[result.setup.scheduled],
                                      design::to_string(designed.verdict),
                                      fmt::join(designed.reasons, "; "))
                              .c_str());
    }
  }
  const auto& v = result.verdicts;
  std::printf("%s\n", fmt::format("verdicts: {} passed, {} warning, {} failed{}", v[0], v[1], v[2],
                                  options.strict && v[2] > 0 ? " (--strict: exit 1)" : "")
                          .c_str());
  if (into)
    std::printf("comparison in %s\n", path_inside(out, comparison_file).string().c_str());
  std::printf("results in %s\n", out.string().c_str());
  // Like a failed check of `evaluate --check`: the design ran, and a breakpoint failed its own.
  return options.strict && v[2] > 0 ? 1 : 0;
}

}  // namespace

void add_design_request_options(CLI::App& command, DesignOptions& options, bool required) {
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

void register_design(CommandRegistry& commands) {
  const auto options = std::make_shared<DesignOptions>();
  CLI::App& command = commands.add(
      "design",
      "Design a gain_table controller from the model: operating points, local models, tuning "
      "rule, closed-loop checks",
      [options] { return design(*options); });
  command.add_option("experiment", options->experiment, "Experiment file (YAML)")->required();
  add_design_request_options(command, *options, true);
  command.add_option("--rule", options->rule, "Tuning rule (default simc-pi)")
      ->check(CLI::IsMember(design::tuning_rule_names()));
  command.add_option("--tau-c", options->tau_c,
                     "Closed-loop time constant (lambda) of every loop (default: its theta)");
  command
      .add_option("--response", options->response,
                  "Fit the models to the linear model's or the nonlinear plant's step response")
      ->check(CLI::IsMember({"linear", "nonlinear"}));
  command.add_option("--optimise", options->optimise,
                     "Then tune each point's gains with this optimizer plugin on the point's "
                     "closed-loop check, from the rule's gains");
  command.add_option("--optimise-settings", options->optimise_settings,
                     "The optimizer's settings, YAML (default {})");
  command
      .add_option("--optimise-evaluations", options->optimise_evaluations,
                  "Evaluations at each point (default 100 per gain searched)")
      ->check(whole_number(1, limits::training_evaluations,
                           "a number of evaluations (limits::training_evaluations)"));
  command
      .add_option("--optimise-seed", options->optimise_seed,
                  "Seed of the local optimisation (default 0)")
      ->check(whole_number(0, kAnySeed, "a seed"));
  command.add_option("--optimise-smoothness", options->optimise_smoothness,
                     "Weight of the penalty on gain jumps between neighbouring breakpoints "
                     "(default 0: none)");
  command.add_option("--threshold", options->thresholds,
                     "A verdict threshold, KEY=VALUE (repeatable; keys in "
                     "docs/gain-scheduling.md#verdicts)");
  command.add_flag("--strict", options->strict, "Exit 1 when a breakpoint's verdict is failed");
  auto* into = command.add_option("--into", options->into,
                                  "Also write an experiment that includes this one and the table, "
                                  "for `run` to compare (needs --as)");
  auto* as = command.add_option("--as", options->as, "Name of the experiment --into writes");
  into->needs(as);
  as->needs(into);
  command.add_option("--name", options->name,
                     "Name of the written controller (default designed_<rule>)");
  command.add_option("--out", options->out, "Output folder")->check(folder());
  command.add_flag("--force", options->force, "Overwrite existing results");
  command.add_flag("--plot", options->plot,
                   "Also draw the loops' Bode plots and step responses with gnuplot");
}

}  // namespace gs::cli
