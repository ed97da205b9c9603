#include <fmt/format.h>

#include "gainsched/engine/training/training.hpp"
#include "gainsched/optimizer.hpp"

namespace gs {

nlohmann::json to_json(const std::vector<LearningCurvePoint>& curve) {
  nlohmann::json json = nlohmann::json::array();
  for (const auto& p : curve) {
    json.push_back({{"batch", p.batch},
                    {"evaluations", p.evaluations},
                    {"best", exact_json(p.best)},
                    {"batch_best", exact_json(p.batch_best)},
                    {"batch_median", exact_json(p.batch_median)},
                    {"seconds", exact_json(p.seconds)}});
  }
  return json;
}

std::vector<LearningCurvePoint> learning_curve_from_json(const nlohmann::json& json) {
  std::vector<LearningCurvePoint> curve;
  for (const auto& p : json) {
    LearningCurvePoint point;
    point.batch = p.at("batch").get<std::size_t>();
    point.evaluations = p.at("evaluations").get<std::size_t>();
    point.best = exact_double(p.at("best"), "curve best");
    point.batch_best = exact_double(p.at("batch_best"), "curve batch_best");
    point.batch_median = exact_double(p.at("batch_median"), "curve batch_median");
    point.seconds = exact_double(p.at("seconds"), "curve seconds");
    curve.push_back(point);
  }
  return curve;
}

nlohmann::json to_json(const ViolatingEvaluations& violating) {
  return {{"any", violating.any}, {"hard", violating.hard}};
}

ViolatingEvaluations violating_evaluations_from_json(const nlohmann::json& json) {
  return {json.at("any").get<std::size_t>(), json.at("hard").get<std::size_t>()};
}

std::string describe_violating(const ViolatingEvaluations& violating, std::size_t evaluations) {
  return fmt::format("of the {} evaluations, {} violated a constraint, {} a hard one", evaluations,
                     violating.any, violating.hard);
}

nlohmann::json to_json(const TrainingOutcome& outcome) {
  nlohmann::json json{{"best", exact_json(std::span<const double>(outcome.best))},
                      {"best_cost", exact_json(outcome.best_cost)},
                      {"curve", to_json(outcome.curve)},
                      {"evaluations", outcome.evaluations},
                      {"failures", outcome.failures},
                      {"seconds", exact_json(outcome.seconds)},
                      {"threads", outcome.threads},
                      {"checkpoints_written", outcome.checkpoints_written}};
  // Only with constraints, so that the records of every other training stay as they were.
  if (outcome.violating)
    json["violating_evaluations"] = to_json(*outcome.violating);
  if (outcome.resumed_at_batch)
    json["resumed_at_batch"] = *outcome.resumed_at_batch;
  if (outcome.cloning)
    json["cloning"] = to_json(*outcome.cloning);
  return json;
}

TrainingOutcome training_outcome_from_json(const nlohmann::json& json) {
  TrainingOutcome outcome;
  outcome.best = exact_doubles(json.at("best"), "best");
  outcome.best_cost = exact_double(json.at("best_cost"), "best_cost");
  outcome.curve = learning_curve_from_json(json.at("curve"));
  outcome.evaluations = json.at("evaluations").get<std::size_t>();
  outcome.failures = json.at("failures").get<std::size_t>();
  outcome.seconds = exact_double(json.at("seconds"), "seconds");
  outcome.threads = json.at("threads").get<std::size_t>();
  outcome.checkpoints_written = json.at("checkpoints_written").get<std::size_t>();
  if (json.contains("violating_evaluations"))
    outcome.violating = violating_evaluations_from_json(json.at("violating_evaluations"));
  if (json.contains("resumed_at_batch"))
    outcome.resumed_at_batch = json.at("resumed_at_batch").get<std::size_t>();
  if (json.contains("cloning"))
    outcome.cloning = cloning_report_from_json(json.at("cloning"));
  return outcome;
}

}  // namespace gs
