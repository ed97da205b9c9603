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
#include "gainsched/engine/design/tuning_rules.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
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

int design(const DesignOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  const design::DesignRequest request = design::design_request(options);
  design::check_table_name(*experiment, options, request);
  const fs::path out = options.out.empty() ? default_output_folder(experiment->name(),
                                                                   "design-" + request.table_name)
                                           : fs::path(options.out);
  const OutputClaim claim =
      prepare_output(out,
                     {"controller.yaml", "experiment.yaml", "operating_points.csv",
                      "local_designs.csv", "report.json"},
                     options.force);
  const design::GainScheduleDesign result = design::design_into_folder(
      *experiment, options.experiment, request,
      design::designed_table_header(options.experiment, options, request), out);
  const Plant& plant = experiment->plant();
  for (const auto& designed : result.points) {
    if (!designed.usable())
      report_problem(plant, result.setup, designed.point, designed.problem);
  }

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
  std::printf("results in %s\n", out.string().c_str());
  return 0;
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
                  "Evaluations at each point (default 200)")
      ->check(whole_number(1, limits::training_evaluations,
                           "a number of evaluations (limits::training_evaluations)"));
  command
      .add_option("--optimise-seed", options->optimise_seed,
                  "Seed of the local optimisation (default 0)")
      ->check(whole_number(0, kAnySeed, "a seed"));
  command.add_option("--name", options->name,
                     "Name of the written controller (default designed_<rule>)");
  command.add_option("--out", options->out, "Output folder")->check(folder());
  command.add_flag("--force", options->force, "Overwrite existing results");
}

}  // namespace gs::cli
