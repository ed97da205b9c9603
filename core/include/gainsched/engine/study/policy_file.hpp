#pragma once
// policy.json: a controller's trained parameters (Controller::save()) and, under the key
// "gainsched", the record of what they were trained for: the controller's name and plugin, the
// experiment, the parameter layout and the experiment's fingerprint (fingerprint.hpp).
//
// A policy is loaded only into the controller it was trained for: another controller name,
// plugin, experiment, parameter layout, plant or loop is refused, naming each difference,
// unless the caller allows foreign policies (then each is a warning). A policy without a record
// (written by hand, or the paper's policies in examples/cstr_paper/policies/) is accepted when
// its layout fits the controller, with a note saying it could not be checked. Either way the
// loaded parameters must lie within the controller's parameter bounds, as in the YAML.

#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "gainsched/controller.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs {

class Experiment;

/// The record stored under "gainsched" in policy.json, for `controller` of `experiment` whose
/// parameters are laid out as `trained.parameter_space()`.
nlohmann::json policy_record(const Experiment& experiment, const std::string& controller,
                             const Controller& trained);

/// The JSON of a policy file; ConfigError naming `file` when it cannot be read (a folder, a
/// missing file) or is not JSON (a syntax error, a number out of range such as 1e999).
nlohmann::json read_policy_file(const std::filesystem::path& file);

struct PolicyLoadOptions {
  bool allow_foreign = false;  ///< a record of another training is a warning, not an error
  std::function<void(const std::string&)> warn;  ///< told the warnings and notes
};

/// Loads `policy` (read from `file`) into `controller`, the one named `name` of `experiment`,
/// checking its record and its parameter bounds as the header says. ConfigError naming the
/// file for bad input; PluginFailure naming the plugin when the plugin's load() fails
/// otherwise.
void load_policy(const Experiment& experiment, const std::string& name,
                 PluginPtr<Controller>& controller, const nlohmann::json& policy,
                 const std::filesystem::path& file, const PolicyLoadOptions& options);

}  // namespace gs
