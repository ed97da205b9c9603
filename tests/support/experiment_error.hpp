#pragma once
// The ConfigError an experiment text is refused with, and a table row of refused files: the
// tests of bad experiment files state the messages they expect through these.

#include <exception>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

namespace gs::testing {

/// The message of the ConfigError that loading `yaml` throws; a test failure when it throws
/// anything else or nothing.
inline std::string error_of(const std::string& yaml) {
  try {
    Experiment::parse(yaml, "bad.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a ConfigError, got: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected a ConfigError for:\n" << yaml;
  return "";
}

/// A refused file: what it shows, its text, and the parts its message must hold.
struct BadFile {
  const char* what;
  std::string yaml;
  std::vector<std::string> expected;
};

/// GoogleTest names a parameter by what it shows.
inline void PrintTo(const BadFile& file, std::ostream* out) {
  *out << file.what;
}

}  // namespace gs::testing
