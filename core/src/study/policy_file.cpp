#include "gainsched/engine/study/policy_file.hpp"

#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/training/fingerprint.hpp"
#include "gainsched/error.hpp"

namespace gs {

namespace {

// The parts of the fingerprint a trained controller's behaviour depends on (its training, the
// scenarios and the run do not change what the parameters mean).
bool matters_for_a_policy(const std::string& difference) {
  for (const char* part : {"plant", "loop", "plugin plant ", "plugin controller "}) {
    if (difference.rfind(part, 0) == 0)
      return true;
  }
  return false;
}

// Each way the record differs from `name` of `experiment` with layout `space`.
std::vector<std::string> record_differences(const nlohmann::json& record,
                                            const Experiment& experiment, const std::string& name,
                                            const ParameterSpace& space) {
  std::vector<std::string> found;
  const auto compare = [&](const char* key, const nlohmann::json& now) {
    const nlohmann::json recorded = record.value(key, nlohmann::json());
    if (!recorded.is_null() && recorded != now)
      found.push_back(fmt::format("{} {} (trained for {})", key, now.dump(), recorded.dump()));
  };
  compare("controller", name);
  compare("plugin", experiment.controller_spec(name).plugin);
  compare("experiment", experiment.name());
  compare("parameters", space.names);
  if (record.contains("fingerprint")) {
    for (auto& difference :
         fingerprint_differences(experiment_fingerprint(experiment, name), record["fingerprint"])) {
      if (matters_for_a_policy(difference))
        found.push_back(std::move(difference));
    }
  }
  return found;
}

}  // namespace

nlohmann::json policy_record(const Experiment& experiment, const std::string& controller,
                             const Controller& trained) {
  return {{"controller", controller},
          {"plugin", experiment.controller_spec(controller).plugin},
          {"experiment", experiment.name()},
          {"parameters", trained.parameter_space().names},
          {"fingerprint", experiment_fingerprint(experiment, controller)}};
}

nlohmann::json read_policy_file(const std::filesystem::path& file) {
  std::error_code error;
  if (std::filesystem::is_directory(file, error)) {
    throw ConfigError(fmt::format(
        "policy file '{}' is a folder: expected a policy.json file (e.g. {}/policy.json)",
        file.string(), file.string()));
  }
  const std::string text = read_file(file);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(
        fmt::format("policy file '{}' is not valid JSON: {}", file.string(), e.what()));
  }
}

void load_policy(const Experiment& experiment, const std::string& name,
                 PluginPtr<Controller>& controller, const nlohmann::json& policy,
                 const std::filesystem::path& file, const PolicyLoadOptions& options) {
  const ParameterSpace space = controller->parameter_space();
  const auto tell = [&](const std::string& text) {
    if (options.warn)
      options.warn(text);
  };
  if (policy.is_object() && policy.contains("gainsched") && policy["gainsched"].is_object()) {
    const std::vector<std::string> differences =
        record_differences(policy["gainsched"], experiment, name, space);
    if (!differences.empty()) {
      const std::string list = fmt::format("{}", fmt::join(differences, "; "));
      if (!options.allow_foreign) {
        throw ConfigError(fmt::format(
            "policy file '{}' was trained for another controller or experiment: this is {}; "
            "pass --allow-foreign-policy to use it anyway",
            file.string(), list));
      }
      tell(
          fmt::format("policy file '{}' was trained for another controller or experiment ({}): "
                      "used anyway, as --allow-foreign-policy says",
                      file.string(), list));
    }
  } else {
    tell(
        fmt::format("policy file '{}' has no record of what it was trained for (no "
                    "\"gainsched\" key): it is used because its parameters fit controller '{}'",
                    file.string(), name));
  }
  try {
    controller->load(policy);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("policy file '{}': {}", file.string(), e.what()));
  } catch (const std::exception& e) {
    throw PluginFailure(fmt::format("controller plugin '{}' could not load '{}': {}",
                                    controller.plugin_name(), file.string(), e.what()));
  }
  // The same bounds as the experiment file's: a policy is not a way around them.
  const std::vector<double> values = controller->parameters();
  for (std::size_t i = 0; i < values.size() && i < space.size(); ++i) {
    if (!std::isfinite(values[i]) || values[i] < space.lower[i] || values[i] > space.upper[i]) {
      throw ConfigError(
          fmt::format("policy file '{}': parameter {} is {}, outside its bounds [{}, {}] (those of "
                      "controller '{}' in {})",
                      file.string(), space.names[i], values[i], space.lower[i], space.upper[i],
                      name, experiment.document().file().string()));
    }
  }
}

}  // namespace gs
