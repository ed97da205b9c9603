#pragma once
// The record a study keeps of each training it has finished, so that a resumed study takes the
// training as it was instead of running it again.

#include <filesystem>
#include <optional>
#include <string>

#include "gainsched/training.hpp"

namespace gs::detail {

/// Writes `outcome` of training `controller` of `experiment` with `spec` into `file`, atomically.
void write_training_record(const std::filesystem::path& file, const std::string& experiment,
                           const std::string& controller, const TrainingSpec& spec,
                           const TrainingOutcome& outcome);

/// The outcome recorded in `file`. ConfigError, naming the file, when it is not a record or is
/// the record of another training (another experiment, controller, or any field of the spec).
TrainingOutcome read_training_record(const std::filesystem::path& file,
                                     const std::string& experiment, const std::string& controller,
                                     const TrainingSpec& spec);

}  // namespace gs::detail
