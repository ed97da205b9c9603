#include "robustness.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "gainsched/csv.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "loop/median.hpp"

namespace gs::detail {

double quantile_of_sorted(std::span<const double> sorted, double q) {
  if (sorted.empty())
    return std::nan("");
  const double h = static_cast<double>(sorted.size() - 1) * q;
  const auto below = static_cast<std::size_t>(std::floor(h));
  if (below + 1 >= sorted.size())
    return sorted.back();
  return sorted[below] + (h - static_cast<double>(below)) * (sorted[below + 1] - sorted[below]);
}

double Robustness::failed_share() const {
  return rollouts == 0 ? std::nan("") : static_cast<double>(failed) / static_cast<double>(rollouts);
}

double Robustness::violated_share() const {
  return rollouts == 0 ? std::nan("")
                       : static_cast<double>(violated) / static_cast<double>(rollouts);
}

namespace {

bool violated_any(const std::vector<ViolationSummary>& rollout) {
  return std::any_of(rollout.begin(), rollout.end(), [](const ViolationSummary& s) {
    return s.level.steps_violated > 0 || s.rate.steps_violated > 0;
  });
}

std::string cell(double v) {
  return std::isnan(v) ? "n/a" : fmt::format("{:.4g}", v);
}

std::string percent(double share) {
  return std::isnan(share) ? "n/a" : fmt::format("{:.3g} %", 100.0 * share);
}

}  // namespace

Robustness robustness_of(const std::vector<StudyEvaluation>& evaluations,
                         const std::string& controller, const std::string& scenario) {
  Robustness r;
  std::vector<double> rewards;
  for (const auto& e : evaluations) {
    if (e.controller != controller || e.scenario != scenario)
      continue;
    rewards.insert(rewards.end(), e.rewards.begin(), e.rewards.end());
    r.failed += e.failed_reps;
    r.rollouts += e.rewards.size() + e.failed_reps;
    r.violated += static_cast<std::size_t>(
        std::count_if(e.violations.begin(), e.violations.end(), violated_any));
  }
  std::erase_if(rewards, [](double v) { return std::isnan(v); });
  std::sort(rewards.begin(), rewards.end());
  r.median = median_of_sorted(rewards);
  r.p10 = quantile_of_sorted(rewards, 0.1);
  r.worst = rewards.empty() ? std::nan("") : rewards.front();
  return r;
}

DrawnBoundGap drawn_bound_gap(const std::vector<StudyEvaluation>& evaluations,
                              const std::string& controller, const std::string& scenario,
                              const std::vector<double>& bound_rewards) {
  std::vector<double> gaps;
  for (const auto& e : evaluations) {
    if (e.controller != controller || e.scenario != scenario)
      continue;
    for (std::size_t j = 0; j < e.rewards.size(); ++j) {
      const std::size_t rep = e.reward_reps.at(j);
      if (rep < bound_rewards.size() && !std::isnan(bound_rewards[rep]) &&
          !std::isnan(e.rewards[j]))
        gaps.push_back(bound_rewards[rep] - e.rewards[j]);
    }
  }
  std::sort(gaps.begin(), gaps.end());
  DrawnBoundGap gap;
  gap.rollouts = gaps.size();
  gap.median = median_of_sorted(gaps);
  gap.worst = gaps.empty() ? std::nan("") : gaps.back();
  return gap;
}

nlohmann::json to_json(const DrawnBoundGap& gap) {
  return {{"rollouts", gap.rollouts}, {"median", gap.median}, {"worst", gap.worst}};
}

nlohmann::json to_json(const Robustness& r) {
  return {{"rollouts", r.rollouts},
          {"failed", r.failed},
          {"violated", r.violated},
          {"failed_share", r.failed_share()},
          {"violated_share", r.violated_share()},
          {"median", r.median},
          {"p10", r.p10},
          {"worst", r.worst}};
}

std::vector<std::string> sampled_test_scenarios(const Experiment& experiment,
                                                const StudyPlan& plan) {
  std::vector<std::string> sampled;
  for (const auto& s : plan.test_scenarios) {
    if (!experiment.scenario(s).sampled_parameters.empty())
      sampled.push_back(s);
  }
  return sampled;
}

std::string robustness_table(const StudyPlan& plan, const std::vector<std::string>& sampled,
                             const nlohmann::json& robustness) {
  std::string table =
      "| controller | scenario | rollouts | median | 10th percentile | worst | failed | "
      "violated a limit |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : plan.controllers) {
    for (const auto& s : sampled) {
      const nlohmann::json& r = robustness.at(c).at(s);
      const auto number = [&](const char* key) {
        return r.at(key).is_null() ? std::nan("") : r.at(key).get<double>();
      };
      table += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", c, s,
                           r.at("rollouts").get<std::size_t>(), cell(number("median")),
                           cell(number("p10")), cell(number("worst")),
                           percent(number("failed_share")), percent(number("violated_share")));
    }
  }
  return table;
}

std::string cost_samples_csv(const StudyPlan& plan, const std::vector<StudyEvaluation>& evaluations,
                             const std::string& scenario) {
  std::string text = "controller,index,seed,cost\n";
  for (std::size_t c = 0; c < plan.controllers.size(); ++c) {
    for (const auto& e : evaluations) {
      if (e.controller != plan.controllers[c] || e.scenario != scenario)
        continue;
      for (const double reward : e.rewards) {
        text += fmt::format("{},{},{},{:.17g}\n", csv_field(e.controller), c + 1, e.seed_index,
                            -reward);
      }
    }
  }
  return text;
}

}  // namespace gs::detail
