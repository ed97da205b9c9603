#include "policy_evaluation.hpp"

#include <algorithm>
#include <memory>
#include <numeric>
#include <optional>
#include <span>
#include <thread>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "gainsched/engine/distributed/distributed.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/loop/closed_loop.hpp"
#include "gainsched/engine/training/thread_pool.hpp"
#include "gainsched/error.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/random.hpp"

namespace gs::detail {

namespace {

// An evaluation with the log lines of its failed rollouts, which rank 0 prints in order.
struct EvaluatedPair {
  StudyEvaluation evaluation;
  std::vector<std::string> notes;
};

EvaluatedPair evaluate_pair(ClosedLoop& loop, const StudyPlan& plan, const StudyPolicy& policy,
                            const Scenario& scenario) {
  EvaluatedPair pair;
  StudyEvaluation& evaluation = pair.evaluation;
  evaluation.controller = policy.controller;
  evaluation.seed_index = policy.seed_index;
  evaluation.scenario = scenario.name;
  evaluation.first_rollout = Trajectory(loop.trajectory_columns(scenario));
  loop.controller().set_parameters(policy.parameters);
  EstimationErrors estimation;
  for (std::size_t rep = 0; rep < plan.reps; ++rep) {
    // The same noise for every policy: rollout `rep` is a paired comparison.
    const std::uint64_t seed = derive_seed(plan.seed, {rep});
    try {
      const EpisodeResult episode =
          loop.run(scenario, seed, plan.noise, rep == 0 ? &evaluation.first_rollout : nullptr);
      evaluation.rewards.push_back(-episode.total_cost);
      evaluation.violations.push_back(episode.violations);
      if (episode.estimation.size() > 0)
        estimation.merge(episode.estimation);
    } catch (const IntegrationError& e) {
      ++evaluation.failed_reps;
      pair.notes.push_back(fmt::format("{} seed {} on {}: rollout {} failed: {}", policy.controller,
                                       policy.seed_index, scenario.name, rep, e.what()));
    }
  }
  evaluation.controller_statistics = loop.controller().statistics();
  if (const Estimator* estimator = loop.estimator()) {
    evaluation.estimation =
        estimator_summary(loop.estimator_plugin().plugin_name(), estimator->variable_names(),
                          estimation, estimator->statistics());
  }
  evaluation.mean_reward =
      evaluation.rewards.empty()
          ? std::nan("")
          : std::accumulate(evaluation.rewards.begin(), evaluation.rewards.end(), 0.0) /
                static_cast<double>(evaluation.rewards.size());
  return pair;
}

// A ViolationMetrics as [steps, largest, integrated, first time or null], doubles exact.
nlohmann::json exact_metrics(const ViolationMetrics& m) {
  return {m.steps_violated, exact_json(m.largest_violation), exact_json(m.integrated_violation),
          m.first_violation_time ? exact_json(*m.first_violation_time) : nlohmann::json(nullptr)};
}

ViolationMetrics metrics_from_json(const nlohmann::json& json) {
  ViolationMetrics m;
  m.steps_violated = json.at(0).get<std::size_t>();
  m.largest_violation = exact_double(json.at(1), "largest_violation");
  m.integrated_violation = exact_double(json.at(2), "integrated_violation");
  if (!json.at(3).is_null())
    m.first_violation_time = exact_double(json.at(3), "first_violation_time");
  return m;
}

nlohmann::json violations_json(const std::vector<std::vector<ViolationSummary>>& reps) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& rep : reps) {
    nlohmann::json row = nlohmann::json::array();
    for (const ViolationSummary& s : rep)
      row.push_back({exact_metrics(s.level), exact_metrics(s.rate)});
    out.push_back(std::move(row));
  }
  return out;
}

std::vector<std::vector<ViolationSummary>> violations_from_json(const nlohmann::json& json) {
  std::vector<std::vector<ViolationSummary>> reps;
  for (const auto& row : json) {
    auto& rep = reps.emplace_back();
    for (const auto& s : row)
      rep.push_back({metrics_from_json(s.at(0)), metrics_from_json(s.at(1))});
  }
  return reps;
}

// Every double as its bits (exact_json), so rank 0 writes what the rank that ran it computed.
nlohmann::json to_json(const EvaluatedPair& pair) {
  const StudyEvaluation& e = pair.evaluation;
  return {{"rewards", exact_json(std::span<const double>(e.rewards))},
          {"mean_reward", exact_json(e.mean_reward)},
          {"failed_reps", e.failed_reps},
          {"violations", violations_json(e.violations)},
          {"controller_statistics", e.controller_statistics},
          {"estimation", e.estimation},
          {"columns", e.first_rollout.columns()},
          {"first_rollout", exact_json(std::span<const double>(e.first_rollout.values()))},
          {"notes", pair.notes}};
}

EvaluatedPair pair_from_json(const nlohmann::json& json, const StudyPolicy& policy,
                             const std::string& scenario) {
  EvaluatedPair pair;
  StudyEvaluation& e = pair.evaluation;
  e.controller = policy.controller;
  e.seed_index = policy.seed_index;
  e.scenario = scenario;
  e.rewards = exact_doubles(json.at("rewards"), "rewards");
  e.mean_reward = exact_double(json.at("mean_reward"), "mean_reward");
  e.failed_reps = json.at("failed_reps").get<std::size_t>();
  e.violations = violations_from_json(json.at("violations"));
  e.controller_statistics = json.at("controller_statistics");
  e.estimation = json.at("estimation");
  e.first_rollout = Trajectory(json.at("columns").get<std::vector<std::string>>(),
                               exact_doubles(json.at("first_rollout"), "first_rollout"));
  pair.notes = json.at("notes").get<std::vector<std::string>>();
  return pair;
}

}  // namespace

std::vector<StudyEvaluation> evaluate_policies(const Experiment& experiment, const StudyPlan& plan,
                                               const std::vector<StudyPolicy>& policies,
                                               std::size_t threads, const StudyLog& log) {
  const std::size_t scenarios = plan.test_scenarios.size();
  const std::size_t count = policies.size() * scenarios;
  const int ranks = distributed::job_size();
  // Not a structured binding: the lambdas below capture these (clang 14 cannot capture bindings).
  const std::pair<std::size_t, std::size_t> share =
      distributed::slice(count, distributed::job_rank(), ranks);
  const std::size_t first = share.first;
  const std::size_t last = share.second;

  std::vector<EvaluatedPair> mine(last - first);
  distributed::collectively("evaluating the policies", [&] {
    // The loops are made here, on one thread: a plugin's factory need not be thread-safe.
    std::vector<std::unique_ptr<ClosedLoop>> loops;
    for (std::size_t pair = first; pair < last; ++pair) {
      loops.push_back(std::make_unique<ClosedLoop>(
          experiment.plant(), experiment.loop(), experiment.integrator(),
          experiment.create_controller(policies[pair / scenarios].controller)));
      loops.back()->set_estimator(
          experiment.create_estimator(policies[pair / scenarios].controller),
          experiment.estimator_measurements());
    }
    const std::size_t wanted =
        threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads;
    ThreadPool pool(std::clamp<std::size_t>(mine.size(), 1, wanted));
    pool.run(mine.size(), [&](std::size_t task, std::size_t /*worker*/) {
      const std::size_t pair = first + task;
      mine[task] = evaluate_pair(*loops[task], plan, policies[pair / scenarios],
                                 experiment.scenario(plan.test_scenarios[pair % scenarios]));
    });
  });

  std::vector<EvaluatedPair> all;
  if (ranks == 1) {
    all = std::move(mine);
  } else {
    nlohmann::json part = nlohmann::json::array();
    for (const auto& pair : mine)
      part.push_back(to_json(pair));
    const std::vector<std::string> parts = distributed::gather(part.dump());
    if (!distributed::is_job_root())
      return {};
    for (int r = 0; r < ranks; ++r) {
      const auto [begin, end] = distributed::slice(count, r, ranks);
      const nlohmann::json received = nlohmann::json::parse(parts[static_cast<std::size_t>(r)]);
      if (received.size() != end - begin) {
        throw Error(fmt::format("rank {} returned {} evaluations for pairs [{}, {})", r,
                                received.size(), begin, end));
      }
      for (std::size_t pair = begin; pair < end; ++pair) {
        all.push_back(pair_from_json(received[pair - begin], policies[pair / scenarios],
                                     plan.test_scenarios[pair % scenarios]));
      }
    }
  }

  std::vector<StudyEvaluation> evaluations;
  for (auto& pair : all) {
    for (const auto& note : pair.notes)
      log(note);
    evaluations.push_back(std::move(pair.evaluation));
  }
  return evaluations;
}

}  // namespace gs::detail
