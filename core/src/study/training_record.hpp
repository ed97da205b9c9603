#pragma once
// The record a study keeps of each training it has finished, so that a resumed study takes the
// training as it was instead of running it again.

#include <filesystem>
#include <optional>
#include <string>

#include "gainsched/engine/training/training.hpp"

namespace gs::detail {

/// Writes `outcome` of training `controller` of `experiment` with `spec` into `file`, atomically,
/// with `fingerprint` (experiment_fingerprint(experiment, controller)).
void write_training_record(const std::filesystem::path& file, const std::string& experiment,
                           const std::string& controller, const TrainingSpec& spec,
                           const nlohmann::json& fingerprint, const TrainingOutcome& outcome);

/// The outcome recorded in `file`. ConfigError, naming the file, when it is not a record or is
/// the record of another training (another experiment, controller, any field of the spec, or
/// any part of the fingerprint, each named).
TrainingOutcome read_training_record(const std::filesystem::path& file,
                                     const std::string& experiment, const std::string& controller,
                                     const TrainingSpec& spec, const nlohmann::json& fingerprint);

}  // namespace gs::detail
