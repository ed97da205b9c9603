#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "gainsched/csv.hpp"
#include "gainsched/engine/analysis/metrics.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/loop/controller_statistics.hpp"
#include "gainsched/engine/study/plots.hpp"
#include "gainsched/engine/study/policy_file.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/version.hpp"
#include "statistics.hpp"

namespace gs {

namespace fs = std::filesystem;

namespace {

nlohmann::json spread_json(const detail::Spread& s) {
  return {{"median", s.median}, {"mean", s.mean}, {"min", s.min}, {"max", s.max}};
}

std::string number(double v) {
  return std::isnan(v) ? "n/a" : fmt::format("{:.4g}", v);
}

/// Test rewards per seed (each seed's mean over reps) of one controller on one scenario.
std::vector<double> rewards_per_seed(const StudyResult& result, const std::string& controller,
                                     const std::string& scenario) {
  std::vector<double> values;
  for (const auto& e : result.evaluations) {
    if (e.controller == controller && e.scenario == scenario)
      values.push_back(e.mean_reward);
  }
  return values;
}

// Every rollout of every seed of `controller` on `scenario`.
std::vector<std::vector<ViolationSummary>> violations_of(const StudyResult& result,
                                                         const std::string& controller,
                                                         const std::string& scenario) {
  std::vector<std::vector<ViolationSummary>> all;
  for (const auto& e : result.evaluations) {
    if (e.controller == controller && e.scenario == scenario)
      all.insert(all.end(), e.violations.begin(), e.violations.end());
  }
  return all;
}

std::string limit_text(const nlohmann::json& c, bool rate) {
  if (rate)
    return fmt::format("\\|move\\| <= {}", number(c["max_rate"].get<double>()));
  if (c.contains("min") && c.contains("max")) {
    return fmt::format("[{}, {}]", number(c["min"].get<double>()), number(c["max"].get<double>()));
  }
  return c.contains("max") ? fmt::format("<= {}", number(c["max"].get<double>()))
                           : fmt::format(">= {}", number(c["min"].get<double>()));
}

std::string median_worst(const nlohmann::json& metric) {
  const auto text = [](const nlohmann::json& v) {
    return v.is_null() ? std::string("none") : number(v.get<double>());
  };
  return fmt::format("{} / {}", text(metric["median"]), text(metric["worst"]));
}

// One row per controller, scenario, constraint and limit (level, rate) of `violations`
// (controller -> scenario -> violations_to_json).
std::string violation_table(const StudyPlan& plan, const nlohmann::json& violations) {
  std::string table =
      "| controller | scenario | variable | limit | rollouts violated | steps violated | "
      "largest violation | integrated violation | first violation time |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : plan.controllers) {
    for (const auto& s : plan.test_scenarios) {
      if (!violations.contains(c) || !violations[c].contains(s))
        continue;
      for (const auto& constraint : violations[c][s]) {
        for (const bool rate : {false, true}) {
          const char* key = rate ? "rate" : "level";
          if (!constraint.contains(key))
            continue;
          const nlohmann::json& m = constraint[key];
          table += fmt::format(
              "| {} | {} | {}{} | {} | {} of {} | {} | {} | {} | {} |\n", c, s,
              constraint["variable"].get<std::string>(),
              constraint["hard"].get<bool>() ? "" : " (soft)", limit_text(constraint, rate),
              constraint["rollouts_violated"].get<std::size_t>(),
              constraint["rollouts"].get<std::size_t>(), median_worst(m["steps_violated"]),
              median_worst(m["largest_violation"]), median_worst(m["integrated_violation"]),
              median_worst(m["first_violation_time"]));
        }
      }
    }
  }
  return table;
}

void write_trajectories(const StudyResult& result, const fs::path& folder) {
  create_folder(folder);
  std::map<std::string, std::string> files;  // file name -> contents
  for (const auto& e : result.evaluations) {
    std::string& text = files[fmt::format("{}__{}.csv", e.controller, e.scenario)];
    const Trajectory& t = e.first_rollout;
    if (text.empty()) {
      std::vector<std::string> header{"seed"};
      header.insert(header.end(), t.columns().begin(), t.columns().end());
      text = csv_row(header);
    }
    for (std::size_t r = 0; r < t.rows(); ++r) {
      text += std::to_string(e.seed_index);
      for (std::size_t c = 0; c < t.columns().size(); ++c)
        text += fmt::format(",{:.17g}", t.at(r, c));
      text += "\n";
    }
  }
  for (const auto& [name, text] : files)
    write_file_atomically(path_inside(folder, name), text);
}

struct MetricsTables {
  std::string steps;   ///< step_metrics.csv
  std::string inputs;  ///< input_variation.csv
  /// Per controller and scenario, the medians over seeds of each loop's IAE and ISE and of each
  /// input's total variation.
  nlohmann::json medians;
};

/// step_metrics.csv and input_variation.csv of every first rollout, labelled by controller, seed
/// and scenario, and their medians.
MetricsTables metrics_tables(const Experiment& experiment, const StudyResult& result) {
  std::string steps;
  std::string inputs;
  std::map<std::string, std::map<std::string, std::map<std::string, std::vector<double>>>> totals;
  for (const auto& e : result.evaluations) {
    if (e.first_rollout.rows() == 0)
      continue;
    const TrajectoryMetrics m = compute_metrics(
        e.first_rollout, experiment.loop(), experiment.plant(), experiment.scenario(e.scenario));
    const CsvLabels labels{{"controller", e.controller},
                           {"seed", std::to_string(e.seed_index)},
                           {"scenario", e.scenario}};
    steps += step_metrics_csv(m, labels, steps.empty());
    inputs += input_variation_csv(m, labels, inputs.empty());
    auto& t = totals[e.controller][e.scenario];
    for (const auto& loop : m.loops) {
      t[loop.controlled + ".iae"].push_back(loop.iae);
      t[loop.controlled + ".ise"].push_back(loop.ise);
    }
    for (const auto& input : m.inputs)
      t[input.input + ".total_variation"].push_back(input.total_variation);
  }
  nlohmann::json medians = nlohmann::json::object();
  for (const auto& [controller, scenarios] : totals) {
    for (const auto& [scenario, values] : scenarios) {
      for (const auto& [name, per_seed] : values) {
        medians[controller][scenario][name] = detail::spread_of(per_seed).median;
      }
    }
  }
  return {std::move(steps), std::move(inputs), std::move(medians)};
}

/// Per controller and test scenario, the statistics of its controllers (nmpc: solves, failures,
/// solve times) merged over seeds in the evaluations' order, as summaries show them; empty ones
/// left out.
nlohmann::json merged_controller_statistics(const StudyResult& result) {
  nlohmann::json merged = nlohmann::json::object();
  for (const auto& e : result.evaluations) {
    if (!e.controller_statistics.empty())
      merge_statistics(merged[e.controller][e.scenario], e.controller_statistics);
  }
  for (auto& [controller, scenarios] : merged.items()) {
    for (auto& [scenario, statistics] : scenarios.items())
      statistics = summarize_statistics(statistics);
  }
  return merged;
}

std::string statistic_cell(const nlohmann::json& value) {
  if (value.is_object()) {
    return fmt::format("{} / {} / {}", number(value.at("median").get<double>()),
                       number(value.at("p95").get<double>()),
                       number(value.at("max").get<double>()));
  }
  if (value.is_string())
    return value.get<std::string>();
  return value.is_number() ? value.dump() : std::string("n/a");
}

/// A table of `values[controller][scenario][column]`: a row per controller and test scenario it
/// has, in the reward table's order (the plan's controllers, then its test scenarios), not the
/// JSON's alphabetical one; the columns those of the first entry (every controller has the same
/// loops, inputs and statistics), headed by heading(name, value) and filled by cell(value).
template <class Heading, class Cell>
std::string controller_scenario_table(const StudyPlan& plan, const nlohmann::json& values,
                                      Heading heading, Cell cell) {
  const nlohmann::json& first = values.begin().value().begin().value();
  std::string table = "| controller | scenario |";
  std::string rule = "|---|---|";
  for (const auto& [name, value] : first.items()) {
    table += fmt::format(" {} |", heading(name, value));
    rule += "---|";
  }
  table += "\n" + rule + "\n";
  for (const auto& controller : plan.controllers) {
    for (const auto& scenario : plan.test_scenarios) {
      if (!values.contains(controller) || !values.at(controller).contains(scenario))
        continue;
      const nlohmann::json& row = values.at(controller).at(scenario);
      table += fmt::format("| {} | {} |", controller, scenario);
      for (const auto& [name, value] : first.items())
        table += fmt::format(" {} |", row.contains(name) ? cell(row.at(name)) : "n/a");
      table += "\n";
    }
  }
  return table;
}

/// What write_study writes that is computed from the result: the tables and both summaries.
struct ReportParts {
  std::string curves;  ///< learning_curves.csv
  MetricsTables metrics;
  StudyReport report;  ///< summary.md without its list of plots
};

ReportParts report_parts(const Experiment& experiment, const StudyResult& result) {
  const StudyPlan& plan = result.plan;

  // No wall-clock column, as in `train`'s learning_curve.csv: the timing is in summary.json.
  std::string curves = "controller,seed,batch,evaluations,best,batch_best,batch_median\n";
  nlohmann::json trainings = nlohmann::json::array();
  for (const auto& policy : result.policies) {
    for (const auto& p : policy.training.curve) {
      curves += fmt::format("{},{},{},{},{:.17g},{:.17g},{:.17g}\n", csv_field(policy.controller),
                            policy.seed_index, p.batch, p.evaluations, p.best, p.batch_best,
                            p.batch_median);
    }
    if (policy.trained) {
      trainings.push_back({{"controller", policy.controller},
                           {"seed", policy.training_seed},
                           {"best_cost", policy.training.best_cost},
                           {"evaluations", policy.training.evaluations},
                           {"failed_evaluations", policy.training.failures},
                           {"seconds", policy.training.seconds},
                           {"threads", policy.training.threads}});
      if (policy.training.violating)
        trainings.back()["violating_evaluations"] = to_json(*policy.training.violating);
      if (policy.training.cloning)
        trainings.back()["cloning"] = to_json(*policy.training.cloning);
    }
  }
  MetricsTables tables = metrics_tables(experiment, result);
  const nlohmann::json& metrics = tables.medians;

  // The table of test rewards, as in the paper: one row per controller, one column per scenario.
  nlohmann::json rewards = nlohmann::json::object();
  std::string table = "| controller |";
  std::string rule = "|---|";
  for (const auto& s : plan.test_scenarios) {
    table += fmt::format(" {} |", s);
    rule += "---|";
  }
  table += "\n" + rule + "\n";
  for (const auto& c : plan.controllers) {
    table += fmt::format("| {} |", c);
    for (const auto& s : plan.test_scenarios) {
      const auto per_seed = rewards_per_seed(result, c, s);
      const auto spread = detail::spread_of(per_seed);
      nlohmann::json entry = spread_json(spread);
      entry["per_seed"] = per_seed;
      rewards[c][s] = entry;
      table += per_seed.size() > 1 ? fmt::format(" {} ({} to {}) |", number(spread.median),
                                                 number(spread.min), number(spread.max))
                                   : fmt::format(" {} |", number(spread.median));
    }
    table += "\n";
  }

  // The gap of each controller's median test reward to the scenario's optimal bound.
  nlohmann::json bounds = nlohmann::json::object();
  std::string bound_table;
  if (!result.optimal_bound_costs.empty()) {
    bound_table =
        "| controller | scenario | median test reward | optimal bound | gap |\n"
        "|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < plan.test_scenarios.size(); ++i) {
      const std::string& s = plan.test_scenarios[i];
      const double bound = -result.optimal_bound_costs[i];
      bounds[s]["reward"] = bound;
      for (const auto& c : plan.controllers) {
        const double median = rewards[c][s]["median"].get<double>();
        bounds[s]["gap"][c] = bound - median;
        bound_table += fmt::format("| {} | {} | {} | {} | {} |\n", c, s, number(median),
                                   number(bound), number(bound - median));
      }
    }
  }

  // The constraints' violations over every rollout of every seed: median and worst.
  nlohmann::json violations = nlohmann::json::object();
  for (const auto& c : plan.controllers) {
    for (const auto& s : plan.test_scenarios) {
      const Scenario& scenario = experiment.scenario(s);
      if (!scenario.constraints.empty()) {
        violations[c][s] = violations_to_json(scenario.constraints, violations_of(result, c, s));
      }
    }
  }

  std::string failures;
  for (const auto& e : result.evaluations) {
    if (e.failed_reps > 0) {
      failures += fmt::format("- {} seed {} on {}: {} of {} rollouts failed\n", e.controller,
                              e.seed_index, e.scenario, e.failed_reps, plan.reps);
    }
  }

  const nlohmann::json controller_statistics = merged_controller_statistics(result);

  std::string markdown = fmt::format(
      "# {}\n\nTest reward (minus the total cost of a rollout), the mean over {} {} rollout(s) "
      "per policy; the median over {} training seed(s), with the range in brackets.\n\n{}\n",
      experiment.name(), plan.reps, plan.noise ? "noisy" : "noise-free", plan.seeds, table);
  if (!failures.empty())
    markdown += "Failed rollouts (left out of the means):\n\n" + failures + "\n";
  if (!bound_table.empty()) {
    markdown +=
        "Gap to the optimal bound (`gainsched analyze optimal`: open-loop optimal inputs with the "
        "whole scenario known, noise off; the gap is the bound's reward minus the median test "
        "reward):\n\n" +
        bound_table + "\n";
  }
  if (!violations.empty()) {
    markdown +=
        "Constraint violations over every test rollout of every seed (median / worst; "
        "docs/constraints.md: steps with a violation, the largest, the violation integrated over "
        "time in the variable's unit x " +
        std::string(experiment.plant().time_unit()) + ", the time of the first):\n\n" +
        violation_table(plan, violations) + "\n";
  }
  if (!controller_statistics.empty()) {
    markdown +=
        "Controller statistics over every test rollout of every seed (nmpc: solves, failed "
        "solves by kind, solver iterations, solve times in ms):\n\n" +
        controller_scenario_table(
            plan, controller_statistics,
            [](const std::string& name, const nlohmann::json& value) {
              return value.is_object() ? name + " (median / p95 / max)" : name;
            },
            statistic_cell) +
        "\n";
  }
  if (!metrics.empty()) {
    markdown +=
        "Control metrics of the first rollout (median over seeds; IAE and ISE per loop, "
        "total input variation per input; per-step metrics in metrics/):\n\n" +
        controller_scenario_table(
            plan, metrics, [](const std::string& name, const nlohmann::json&) { return name; },
            [](const nlohmann::json& value) {
              return value.is_number() ? number(value.get<double>()) : std::string("n/a");
            }) +
        "\n";
  }
  markdown +=
      "Training:\n\n| controller | seed | best training cost | evaluations | seconds |\n"
      "|---|---|---|---|---|\n";
  for (const auto& t : trainings) {
    markdown +=
        fmt::format("| {} | {} | {:.6g} | {} | {:.1f} |\n", t["controller"].get<std::string>(),
                    t["seed"].get<std::uint64_t>(), t["best_cost"].get<double>(),
                    t["evaluations"].get<std::size_t>(), t["seconds"].get<double>());
  }
  std::string violating;
  for (const auto& t : trainings) {
    if (!t.contains("violating_evaluations"))
      continue;
    const ViolatingEvaluations counts = violating_evaluations_from_json(t["violating_evaluations"]);
    violating += fmt::format("| {} | {} | {} | {} | {} |\n", t["controller"].get<std::string>(),
                             t["seed"].get<std::uint64_t>(), t["evaluations"].get<std::size_t>(),
                             counts.any, counts.hard);
  }
  if (!violating.empty()) {
    markdown +=
        "\nTraining evaluations that violated a constraint (any limit, a hard one) on the "
        "training scenarios:\n\n| controller | seed | evaluations | violated | violated a hard "
        "limit |\n|---|---|---|---|---|\n" +
        violating;
  }
  std::string cloned;
  for (const auto& t : trainings) {
    if (!t.contains("cloning"))
      continue;
    const CloningReport report = cloning_report_from_json(t["cloning"]);
    cloned += fmt::format("| {} | {} | {} | {} | {:.3g} | {:.3g} |\n",
                          t["controller"].get<std::string>(), t["seed"].get<std::uint64_t>(),
                          report.teacher, report.samples, report.worst_rms(), report.worst_max());
  }
  if (!cloned.empty()) {
    markdown +=
        "\nBehavioural cloning (the start's gains against the teacher's along its trajectories, "
        "relative to each gain's range; the worst gain):\n\n"
        "| controller | seed | teacher | steps | rms | max |\n|---|---|---|---|---|---|\n" +
        cloned;
  }
  nlohmann::json summary{{"gainsched_version", kVersion},
                         {"experiment", experiment.name()},
                         {"experiment_file", fs::absolute(experiment.document().file()).string()},
                         {"budget", plan.budget},
                         {"seeds", plan.seeds},
                         {"reps", plan.reps},
                         {"noise", plan.noise},
                         {"evaluation_seed", plan.seed},
                         {"controllers", plan.controllers},
                         {"test_scenarios", plan.test_scenarios},
                         // The unit of dt and of the metrics' times and time integrals.
                         {"time_unit", std::string(experiment.plant().time_unit())},
                         {"dt", experiment.loop().dt},
                         {"test_reward", rewards},
                         {"optimal_bound", bounds},
                         {"metrics_median", metrics},
                         {"controller_statistics", controller_statistics},
                         {"training", trainings},
                         {"wall_seconds", result.seconds}};
  if (!violations.empty())
    summary["constraint_violations"] = violations;
  // Per controller with an estimator and test scenario, one estimator_summary() per seed.
  for (const auto& e : result.evaluations) {
    if (!e.estimation.empty())
      summary["estimation"][e.controller][e.scenario].push_back(e.estimation);
  }
  return {std::move(curves), std::move(tables), {std::move(summary), std::move(markdown)}};
}

}  // namespace

StudyReport study_report(const Experiment& experiment, const StudyResult& result) {
  return report_parts(experiment, result).report;
}

void write_study(const Experiment& experiment, const StudyResult& result, const fs::path& out,
                 const StudyLog& log) {
  const ReportParts parts = report_parts(experiment, result);

  // Policies, one folder per controller and seed.
  for (const auto& policy : result.policies) {
    const fs::path file =
        path_inside(out, fs::path("policies") / policy.controller /
                             fmt::format("seed{}", policy.seed_index) / "policy.json");
    auto controller = experiment.create_controller(policy.controller);
    controller->set_parameters(policy.parameters);
    nlohmann::json saved = controller->save();
    saved["gainsched"] = policy_record(experiment, policy.controller, *controller);
    saved["gainsched"].update(nlohmann::json{{"trained", policy.trained},
                                             {"seed", policy.training_seed},
                                             {"best_cost", policy.training.best_cost}});
    write_file_atomically(file, saved.dump(1) + "\n");
  }
  write_file_atomically(path_inside(out, "learning_curves.csv"), parts.curves);
  write_trajectories(result, path_inside(out, "trajectories"));
  const fs::path metrics = path_inside(out, "metrics");
  create_folder(metrics);
  write_file_atomically(path_inside(metrics, "step_metrics.csv"), parts.metrics.steps);
  write_file_atomically(path_inside(metrics, "input_variation.csv"), parts.metrics.inputs);

  std::string problem;
  const auto plots = write_plots(experiment, result, out, problem);
  if (!problem.empty())
    log("plots: " + problem);
  std::string markdown = parts.report.markdown;
  if (!plots.empty()) {
    markdown += "\nPlots:\n\n";
    for (const auto& p : plots) {
      if (p.extension() == ".png") {
        markdown += fmt::format("![{}]({})\n", p.stem().string(), fs::relative(p, out).string());
      }
    }
  }
  write_file_atomically(path_inside(out, "summary.md"), markdown);
  write_file_atomically(path_inside(out, "summary.json"), parts.report.summary.dump(2) + "\n");

  // The experiment as it was run: the file itself, next to its results.
  std::ifstream original(experiment.document().file(), std::ios::binary);
  if (original) {
    std::stringstream copy;
    copy << original.rdbuf();
    write_file_atomically(path_inside(out, "experiment.yaml"), copy.str());
  }
}

}  // namespace gs
