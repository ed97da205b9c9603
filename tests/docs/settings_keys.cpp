// settings_keys EXPERIMENT...: the keys the loaders accept, as seen by their allow_only() calls.
//
// Loads each experiment as `validate` does (and its `run:` section as `gainsched run` does) with
// an observer on ConfigNode::allow_only (gainsched/testing/allow_only_observer.hpp), and prints
// every (key path, allowed keys) it saw:
//   keys <path> <key> <key> ...
//   controller <name> <plugin>
//   optimizer <controller name> <optimizer>
// check_settings_tables.py compares them with the settings tables of docs/experiment-files.md,
// so the allow_only() calls stay the one list of valid keys. A file that fails to load is an
// error (exit 1): every file given should be valid.
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/study/study.hpp"
#include "gainsched/testing/allow_only_observer.hpp"

namespace {

std::mutex seen_mutex;
std::map<std::string, std::set<std::string>> seen_keys;

void record(const gs::ConfigNode& node, const std::vector<std::string>& allowed) {
  const std::lock_guard lock(seen_mutex);
  auto& keys = seen_keys[node.path()];
  keys.insert(allowed.begin(), allowed.end());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs("usage: settings_keys EXPERIMENT...\n", stderr);
    return 2;
  }
  gs::testing::observe_allow_only(&record);
  for (int i = 1; i < argc; ++i) {
    try {
      const auto experiment = gs::Experiment::load(argv[i]);
      for (const auto& spec : experiment->controllers()) {
        fmt::print("controller {} {}\n", spec.name, spec.plugin);
        if (spec.training && spec.training->has("optimizer"))
          fmt::print("optimizer {} {}\n", spec.name, (*spec.training)["optimizer"].as_string());
      }
      if (auto run = experiment->document().find("run"))
        gs::parse_study_plan(*run, *experiment);
    } catch (const std::exception& e) {
      fmt::print(stderr, "settings_keys: {}: {}\n", argv[i], e.what());
      return 1;
    }
  }
  gs::testing::observe_allow_only(nullptr);
  for (const auto& [path, keys] : seen_keys) {
    fmt::print("keys {}", path.empty() ? "." : path);
    for (const auto& key : keys)
      fmt::print(" {}", key);
    fmt::print("\n");
  }
  return 0;
}
