#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "experiment/experiment_sections.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/training/training.hpp"
#include "gainsched/error.hpp"
#include "gainsched/limits.hpp"

namespace gs {

namespace {

CloningSpec parse_cloning(const ConfigNode& teacher, const std::optional<ConfigNode>& settings) {
  CloningSpec cloning;
  cloning.teacher = teacher.as_string();
  cloning.where = teacher;
  if (!settings)
    return cloning;
  settings->allow_only({"iterations", "learning_rate", "initial_range"});
  cloning.iterations = settings->get_size("iterations", cloning.iterations);
  if (cloning.iterations > limits::cloning_iterations) {
    (*settings)["iterations"].fail(
        fmt::format("{} iterations is more than the limit of {} (limits::cloning_iterations): "
                    "each is a pass over every recorded teacher step",
                    cloning.iterations, limits::cloning_iterations));
  }
  if (auto rate = settings->find("learning_rate")) {
    cloning.learning_rate = rate->as_double();
    if (!(cloning.learning_rate > 0.0))
      rate->fail(fmt::format("expected a positive step size, found {}", cloning.learning_rate));
  }
  if (auto range = settings->find("initial_range")) {
    cloning.initial_range = range->as_double();
    if (!(cloning.initial_range >= 0.0)) {
      range->fail(
          fmt::format("expected a non-negative half-width, found {}", cloning.initial_range));
    }
  }
  return cloning;
}

// `randomise: {parameters: {<name>: <distribution>, ...}}`, the distributions a scenario's
// `parameters:` takes (docs/uncertainty.md); a fixed value trains on one other plant, which is
// a scenario's business, not randomisation.
std::vector<ParameterDistribution> parse_randomise(const ConfigNode& node,
                                                   const Experiment& experiment) {
  if (!node.is_map())
    node.fail_expected("a mapping with parameters: {<plant parameter>: <distribution>}");
  node.allow_only({"parameters"});
  const ConfigNode parameters = node["parameters"];
  if (!parameters.is_map() || parameters.entries().empty()) {
    parameters.fail_expected(
        "a mapping from plant parameters to distributions (normal, uniform, lognormal or "
        "relative)");
  }
  for (const auto& [name, entry] : parameters.entries()) {
    if (!entry.is_map()) {
      entry.fail(fmt::format(
          "randomise draws parameter '{}' per training episode: expected a distribution "
          "(normal, uniform, lognormal or relative), found a value (a fixed value belongs in "
          "a training scenario's parameters)",
          name));
    }
  }
  const Plant& plant = experiment.plant();
  const LoopSettings& loop = experiment.loop();
  return detail::read_parameter_distributions(
      parameters, plant, experiment.plant_plugin(),
      loop.parameters.empty() ? plant.default_parameters() : loop.parameters);
}

}  // namespace

TrainingSpec parse_training(const ConfigNode& training, const std::string& budget,
                            const Experiment& experiment) {
  const std::vector<std::string> keys{
      "description",      "optimizer", "settings",     "scenarios", "episodes",
      "evaluations",      "noise",     "failure_cost", "seed",      "budgets",
      "checkpoint_every", "start",     "teacher",      "cloning",   "constraint_penalty",
      "randomise"};
  training.allow_only(keys);
  ConfigNode node = training;
  TrainingSpec spec;
  spec.budget = budget;
  if (!budget.empty()) {
    const auto budgets = training.find("budgets");
    std::vector<std::string> names = budgets ? budgets->keys() : std::vector<std::string>{};
    const auto chosen = budgets ? budgets->find(budget) : std::nullopt;
    if (!chosen) {
      const std::string nearest = nearest_name(budget, names);
      (budgets ? *budgets : training)
          .fail(fmt::format("no budget named '{}'{} (budgets: {})", budget,
                            nearest.empty() ? "" : fmt::format("; did you mean '{}'?", nearest),
                            names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "))));
    }
    chosen->allow_only({"description", "settings", "episodes", "evaluations", "noise"});
    node = chosen->layered_over(training);
  }

  spec.optimizer = node["optimizer"].as_string();
  spec.optimizer_settings = node.find("settings").value_or(detail::empty_settings(node));
  const ConfigNode scenarios = node["scenarios"];
  if (scenarios.is_scalar()) {
    spec.scenarios.push_back(scenarios.as_string());
  } else {
    spec.scenarios = scenarios.as_distinct_strings();
    if (spec.scenarios.empty())
      scenarios.fail("expected at least one training scenario");
  }
  for (std::size_t i = 0; i < spec.scenarios.size(); ++i) {
    try {
      experiment.scenario(spec.scenarios[i]);
    } catch (const ConfigError& e) {
      (scenarios.is_scalar() ? scenarios : scenarios.at(i)).fail(e.what());
    }
  }
  if (auto episodes = node.find("episodes")) {
    spec.episodes = episodes->as_size();
    if (spec.episodes == 0)
      episodes->fail("expected at least 1 episode per evaluation, found 0");
    if (spec.episodes > limits::episodes_per_evaluation) {
      episodes->fail(
          fmt::format("{} episodes per evaluation is more than the limit of {} "
                      "(limits::episodes_per_evaluation)",
                      spec.episodes, limits::episodes_per_evaluation));
    }
  }
  spec.evaluations = node.get_size("evaluations", 0);
  if (spec.evaluations > limits::training_evaluations) {
    node["evaluations"].fail(
        fmt::format("{} evaluations is more than the limit of {} "
                    "(limits::training_evaluations)",
                    spec.evaluations, limits::training_evaluations));
  }
  spec.noise = node.get_bool("noise", true);
  if (auto cost = node.find("failure_cost")) {
    spec.failure_cost = cost->as_double();
    // Every episode's cost is a sum of non-negative terms: a failure that costs less than 0
    // would beat every policy that works.
    if (spec.failure_cost < 0.0) {
      cost->fail(
          fmt::format("expected a non-negative cost (a failed evaluation must not beat one "
                      "that succeeds), found {}",
                      spec.failure_cost));
    }
  }
  // Not a budget setting (a budget takes none): read where it is written.
  if (auto penalty = training.find("constraint_penalty")) {
    spec.constraint_penalty = parse_constraint_penalty(*penalty);
    // A penalty on scenarios without limits would change nothing: most likely the constraints
    // were meant for another section.
    const bool limited = std::any_of(
        spec.scenarios.begin(), spec.scenarios.end(),
        [&](const std::string& name) { return !experiment.scenario(name).constraints.empty(); });
    if (!limited) {
      penalty->fail(fmt::format(
          "the training scenarios ({}) declare no constraints to penalise (loop.constraints, "
          "or a scenario's constraints)",
          fmt::join(spec.scenarios, ", ")));
    }
  }
  // Not a budget setting: read where it is written.
  if (auto randomise = training.find("randomise"))
    spec.randomise = parse_randomise(*randomise, experiment);
  if (auto seed = node.find("seed"))
    spec.seed = seed->as_uint64();
  const std::string start =
      node.find("start") ? node["start"].as_choice({"random", "configured", "cloned"}) : "random";
  spec.start_configured = start == "configured";
  // Not budget settings (a budget takes neither): read where they are written.
  const auto teacher = training.find("teacher");
  const auto cloning = training.find("cloning");
  if (start == "cloned") {
    if (!teacher)
      training.fail("start: cloned needs teacher: <a controller of this experiment>");
    spec.cloning = parse_cloning(*teacher, cloning);
    spec.cloning->size_where = node.find("episodes").value_or(*teacher);
  } else if (teacher || cloning) {
    (teacher ? *teacher : *cloning)
        .fail(fmt::format("is only read with start: cloned (start is '{}')", start));
  }
  spec.checkpoint_every = node.get_size("checkpoint_every", spec.checkpoint_every);
  return spec;
}

}  // namespace gs
