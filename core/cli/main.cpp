#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands.hpp"
#include "gainsched/error.hpp"
#include "gainsched/version.hpp"

int main(int argc, char** argv) {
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
      ->check(CLI::NonNegativeNumber);
  simulate_cmd->add_option("--out", simulate.out, "Output folder");
  simulate_cmd->add_flag("--force", simulate.force, "Overwrite existing results");

  std::string validate_file;
  auto* validate_cmd = app.add_subcommand("validate", "Check an experiment file without running it");
  validate_cmd->add_option("experiment", validate_file, "Experiment file (YAML)")->required();

  auto* plugins_cmd = app.add_subcommand("plugins", "List every plugin found, and where");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    if (*simulate_cmd) return gs::cli::simulate(simulate);
    if (*validate_cmd) return gs::cli::validate(validate_file);
    if (*plugins_cmd) return gs::cli::list_plugins();
  } catch (const gs::ConfigError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 2;
}
