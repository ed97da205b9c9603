#pragma once
// What the fuzz targets share: every plugin kept loaded, the shipped experiments, and the report
// of an exception that must not come out.

#include <dlfcn.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "gainsched/engine/experiment/experiment.hpp"

namespace gs::fuzz {

/// Opens every plugin of the build tree (GAINSCHED_PLUGIN_BUILD_DIR) once and never closes it.
/// An experiment's loader opens and closes its plugins; when the last holder closed one, the
/// library went away with its coverage counters still registered with libFuzzer, which then
/// cleared them after each input, writing over whatever the heap had put there since (ASan:
/// heap-use-after-free in TracePC::ClearInlineCounters). Loaded once, they are also fast.
inline void keep_plugins_loaded() {
  static const bool done = [] {
    for (const auto& entry : std::filesystem::directory_iterator(GAINSCHED_PLUGIN_BUILD_DIR)) {
      if (entry.path().extension() != ".so")
        continue;
      if (::dlopen(entry.path().c_str(), RTLD_NOW | RTLD_LOCAL) == nullptr) {
        std::fprintf(stderr, "fuzz: cannot open %s: %s\n", entry.path().c_str(), ::dlerror());
        std::abort();
      }
    }
    return true;
  }();
  (void)done;
}

/// The shipped experiments (GAINSCHED_FUZZ_EXPERIMENTS, colon-separated), loaded once.
inline const std::vector<std::unique_ptr<Experiment>>& shipped_experiments() {
  static const std::vector<std::unique_ptr<Experiment>> experiments = [] {
    keep_plugins_loaded();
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

/// Writes the input about to run to the file FUZZ_LAST_INPUT names (when set), so that when the
/// target hangs, or libFuzzer itself hangs reporting it, and scripts/fuzz.sh ends the process from
/// outside, the input it was running is still there to print. Two system calls per input.
inline void record_input(const std::uint8_t* data, std::size_t size) {
  static const int file = [] {
    const char* path = std::getenv("FUZZ_LAST_INPUT");
    return path == nullptr ? -1 : ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  }();
  if (file < 0)
    return;
  // Short writes are left as they are: the file is a clue for a person, not an input format.
  if (::pwrite(file, data, size, 0) >= 0)
    (void)::ftruncate(file, static_cast<off_t>(size));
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
