#pragma once
// The CLI's subcommands. Each returns the process exit status; errors propagate as exceptions
// and main() maps them to statuses (2: bad input, 1: failed run).

#include <cstdint>
#include <optional>
#include <string>

namespace gs::cli {

struct SimulateOptions {
  std::string experiment;
  std::string controller;  // empty: the experiment's simulate.controller
  std::string scenario;    // empty: the experiment's simulate.scenario
  std::string noise;       // "", "on" or "off"
  std::optional<std::uint64_t> seed;
  std::string out;  // empty: results/<experiment>/simulate-<controller>-<scenario>
  bool force = false;
  bool plot = false;  // also draw plots/ (the figures of `run`)
};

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

struct EvaluateOptions {
  std::string experiment;
  std::string controller;
  std::string policy;                 // empty: the controller as configured
  bool allow_foreign_policy = false;  // a policy trained for something else: warn, not refuse
  std::string scenario;               // empty: the experiment's simulate.scenario
  // Unset: those of `run`'s evaluation rollouts (run.reps, run.noise, run.seed; 10, on, 0).
  std::optional<std::size_t> reps;
  std::string noise;  // "", "on" or "off"
  std::optional<std::uint64_t> seed;
  std::string out;
  bool force = false;
  bool plot = false;  // also draw plots/ of the first rollout (the figures of `run`)
};

struct RunOptions {
  std::string experiment;
  std::string budget;  // empty: none, or the started study's when resuming
  std::optional<std::size_t> seeds;
  std::size_t threads = 0;
  std::string out;
  bool force = false;
  std::string resume;  // a folder holding progress/plan.json: continue that study there
};

int simulate(const SimulateOptions& options);
int run(const RunOptions& options);
int train(const TrainOptions& options);
int evaluate(const EvaluateOptions& options);
int validate(const std::string& experiment);
int list_plugins();

}  // namespace gs::cli
