#include "training_record.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/training/fingerprint.hpp"
#include "gainsched/error.hpp"

namespace gs::detail {

namespace {

constexpr const char* kRecordFormat = "gainsched-finished-training";
constexpr int kRecordVersion = 2;  // 2: with the fingerprint

}  // namespace

void write_training_record(const std::filesystem::path& file, const std::string& experiment,
                           const std::string& controller, const TrainingSpec& spec,
                           const nlohmann::json& fingerprint, const TrainingOutcome& outcome) {
  const nlohmann::json record{{"format", kRecordFormat},
                              {"version", kRecordVersion},
                              {"experiment", experiment},
                              {"controller", controller},
                              {"spec", training_fingerprint(spec)},
                              {"fingerprint", fingerprint},
                              {"outcome", to_json(outcome)}};
  write_file_atomically(file, record.dump(1) + "\n");
}

TrainingOutcome read_training_record(const std::filesystem::path& file,
                                     const std::string& experiment, const std::string& controller,
                                     const TrainingSpec& spec, const nlohmann::json& fingerprint) {
  const std::string text = read_file(file);
  nlohmann::json record;
  try {
    record = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(fmt::format("'{}' is not a training record: {}", file.string(), e.what()));
  }
  if (!record.is_object() || record.value("format", "") != kRecordFormat ||
      record.value("version", 0) != kRecordVersion) {
    throw ConfigError(fmt::format("'{}' is not a training record of format {} version {}",
                                  file.string(), kRecordFormat, kRecordVersion));
  }
  std::string differences;
  const auto differ = [&](const std::string& what, const nlohmann::json& now,
                          const nlohmann::json& recorded) {
    if (now != recorded) {
      differences += fmt::format("{}{} {} (recorded: {})", differences.empty() ? "" : ", ", what,
                                 now.dump(), recorded.dump());
    }
  };
  differ("experiment", experiment, record.value("experiment", nlohmann::json()));
  differ("controller", controller, record.value("controller", nlohmann::json()));
  const nlohmann::json now = training_fingerprint(spec);
  const nlohmann::json recorded = record.value("spec", nlohmann::json::object());
  for (const auto& [key, value] : now.items()) {
    differ("training " + key, value, recorded.value(key, nlohmann::json()));
  }
  if (!differences.empty()) {
    throw ConfigError(fmt::format("'{}' records another training than this run's: {}",
                                  file.string(), differences));
  }
  require_same_fingerprint(fingerprint, record.value("fingerprint", nlohmann::json()),
                           fmt::format("the training record '{}'", file.string()),
                           "resume with the experiment as it was, or start the study again "
                           "(--force, or another --out)");
  try {
    return training_outcome_from_json(record.at("outcome"));
  } catch (const std::exception& e) {
    throw ConfigError(
        fmt::format("'{}': not a valid training record: {}", file.string(), e.what()));
  }
}

}  // namespace gs::detail
