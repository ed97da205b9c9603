// libFuzzer target: any bytes as a policy JSON file.
//
// The bytes are written to a file and read back as a controller's `policy:` setting is
// (gs::read_json_file), then loaded into every controller that reads policies: cirl and mlp
// (gs::Mlp::load_json, at the paper's shapes and at small ones a fuzzer can fill), and pid
// (gs::Controller::load). Only a ConfigError may come out. A policy that loads must save and
// load again unchanged.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "fuzz_support.hpp"
#include "gainsched/config.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"
#include "gainsched/network.hpp"

namespace {

// The paper's networks are large (15 -> 128 -> 128 -> 2 for pure RL): files of their shape are
// hundreds of kilobytes, beyond what a fuzzer mutates well. Small networks of the same plugins
// let it reach every line of the loader; the seed corpus has files of these shapes.
constexpr const char* kSmallControllers = R"(
preset: paper
controllers:
  small_cirl:
    plugin: cirl
    settings: {network: {hidden: []}}
  small_mlp:
    plugin: mlp
    settings: {network: {hidden: [3]}}
)";

// One file per process: libFuzzer's -jobs/-workers run several at once.
std::filesystem::path policy_file() {
  return std::filesystem::temp_directory_path() /
         fmt::format("gainsched-fuzz-policy-{}.json", ::getpid());
}

struct Target {
  const gs::Experiment* experiment;
  std::string controller;
};

struct Targets {
  std::unique_ptr<gs::Experiment> small;
  std::vector<Target> targets;
  std::filesystem::path file;
  gs::ConfigNode policy_node = gs::ConfigNode::parse("{}", "fuzz");
};

Targets& targets() {
  static Targets t = [] {
    Targets made;
    const auto& shipped = gs::fuzz::shipped_experiments();
    const gs::Experiment& paper = *shipped.front();  // setpoint_tracking.yaml
    for (const char* name : {"cirl", "pure_rl", "static_pid"}) {
      made.targets.push_back({&paper, name});
    }
    try {
      made.small = gs::Experiment::parse(kSmallControllers, "fuzz_policy small controllers");
    } catch (...) {
      gs::fuzz::unexpected_exception("the small controllers' experiment");
    }
    for (const char* name : {"small_cirl", "small_mlp"}) {
      made.targets.push_back({made.small.get(), name});
    }
    made.file = policy_file();
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove(policy_file(), ignored);
    });
    made.policy_node = gs::ConfigNode::parse(fmt::format("policy: '{}'", made.file.string()),
                                             "fuzz.yaml")["policy"];
    return made;
  }();
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  targets();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gs::fuzz::record_input(data, size);
  Targets& t = targets();
  {
    std::ofstream out(t.file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) {
      std::fprintf(stderr, "fuzz: cannot write %s\n", t.file.c_str());
      std::abort();
    }
  }
  nlohmann::json policy;
  try {
    policy = gs::read_json_file(t.policy_node);
  } catch (const gs::ConfigError&) {
    return 0;
  } catch (...) {
    gs::fuzz::unexpected_exception("gs::read_json_file");
  }
  for (const Target& target : t.targets) {
    auto controller = target.experiment->create_controller(target.controller);
    try {
      controller->load(policy);
    } catch (const gs::ConfigError&) {
      continue;
    } catch (...) {
      gs::fuzz::unexpected_exception(fmt::format("{}: load()", target.controller).c_str());
    }
    // Loaded: what it saves must load again, to the same parameters.
    const std::vector<double> loaded = controller->parameters();
    try {
      auto copy = target.experiment->create_controller(target.controller);
      copy->load(controller->save());
      if (copy->parameters() != loaded) {
        std::fprintf(stderr, "fuzz: %s: save() then load() changed the parameters\n",
                     target.controller.c_str());
        std::abort();
      }
    } catch (...) {
      gs::fuzz::unexpected_exception(fmt::format("{}: load(save())", target.controller).c_str());
    }
  }
  return 0;
}
