#pragma once
// The study tests' experiment: the paper's static PID with Cb limited below 0.6 (which the
// scenario `up`'s setpoint crosses) and Tc's moves to 1 per step (soft), on two short noisy
// scenarios, written into a scratch folder of its own (`name`_<pid>).

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "gainsched/engine/experiment/experiment.hpp"

namespace gs::testing {

inline std::filesystem::path study_scratch(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::unique_ptr<Experiment> limited_static_pid(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "limited.yaml";
  std::ofstream(file) << "include: \"" << GAINSCHED_SOURCE_DIR
                      << "/examples/cstr_paper/static_pid.yaml\"\n"
                      << R"(name: limited
loop: {constraints: {Cb: {max: 0.6}, Tc: {max_rate: 1.0, type: soft}}}
scenarios:
  up: {steps: 12, setpoints: {Cb: 0.7, V: 100}}
  down: {steps: 12, setpoints: {Cb: 0.2, V: 100}}
)";
  return Experiment::load(file);
}

}  // namespace gs::testing
