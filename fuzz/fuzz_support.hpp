#pragma once
// What the fuzz targets share: the experiments that keep the plugins loaded, and the report of
// an exception that must not come out.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "gainsched/experiment.hpp"

namespace gs::fuzz {

/// The shipped experiments (GAINSCHED_FUZZ_EXPERIMENTS, colon-separated), loaded once. Holding
/// them keeps every plugin library open for the whole run: a library closed and reopened per
/// input would be slow, and would move its coverage counters under libFuzzer's feet.
inline const std::vector<std::unique_ptr<Experiment>>& shipped_experiments() {
  static const std::vector<std::unique_ptr<Experiment>> experiments = [] {
    std::vector<std::unique_ptr<Experiment>> loaded;
    std::stringstream list(GAINSCHED_FUZZ_EXPERIMENTS);
    std::string file;
    while (std::getline(list, file, ':')) {
      try {
        loaded.push_back(Experiment::load(file));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzz: cannot load the shipped experiment %s: %s\n", file.c_str(),
                     e.what());
        std::abort();
      }
    }
    return loaded;
  }();
  return experiments;
}

/// An exception the loaders promise never to throw: print it and abort, which libFuzzer keeps
/// as a crash (with the input that caused it).
[[noreturn]] inline void unexpected_exception(const char* where) {
  try {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: %s threw %s: %s\n", where, typeid(e).name(), e.what());
  } catch (...) {
    std::fprintf(stderr, "fuzz: %s threw something that is not a std::exception\n", where);
  }
  std::abort();
}

}  // namespace gs::fuzz
