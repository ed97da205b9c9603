#pragma once
// The fingerprint of a result: everything that determines it, in a canonical form, stored with
// every checkpoint, training record, study plan and policy, so that a resume, or a policy used
// elsewhere, can tell whether it is still the same problem and, when it is not, say which part
// changed.
//
// Canonical form: the experiment document as loaded (layered over its preset), mappings with
// their keys sorted, numbers as numbers (so `1`, `1.0` and `1e0` are one value, printed in
// their shortest round-trip form), every other scalar as its text; the name and version of
// every plugin it uses; the gainsched version.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/config.hpp"

namespace gs {

class Experiment;

/// A YAML tree in the canonical form above.
nlohmann::json canonical_json(const ConfigNode& node);

/// {"gainsched": version, "plugins": {"<kind> <name>": version, ...}, "experiment": document}.
/// With `controller`, what a training of that controller depends on: the `run`, `simulate`
/// and `analysis` sections and the other controllers are left out.
nlohmann::json experiment_fingerprint(const Experiment& experiment,
                                      const std::string& controller = "");

/// Each difference between the fingerprint `now` and a `recorded` one, named by the part that
/// changed: "plant.settings.K 3 (was 1)", "plugin optimizer pso 1.1 (was 1.0)",
/// "gainsched 0.2.0 (was 0.1.0)", "scenarios.s3 {...} (absent before)", "noise (removed; was
/// ...)". Empty when they are equal.
std::vector<std::string> fingerprint_differences(const nlohmann::json& now,
                                                 const nlohmann::json& recorded);

/// Throws ConfigError "<what> was made for another experiment than '<file>' now is: <each
/// difference>; <what to do>" unless the fingerprints are equal. A `recorded` fingerprint that
/// is null (written before fingerprints existed) is refused as such.
void require_same_fingerprint(const nlohmann::json& now, const nlohmann::json& recorded,
                              const std::string& what, const std::string& advice);

}  // namespace gs
