// libFuzzer target: any bytes as an experiment file.
//
// gs::Experiment::parse may refuse the text with a ConfigError (bad input) or a PluginError (a
// plugin it names is missing or refused); anything else coming out -- another exception, a
// crash, a sanitizer report, a hang -- is a bug.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/error.hpp"

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  gs::fuzz::keep_plugins_loaded();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  gs::fuzz::record_input(data, size);
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto experiment = gs::Experiment::parse(text, "fuzz.yaml");
    // What a run does next with a loaded experiment, short of running it.
    for (const auto& spec : experiment->controllers()) {
      (void)experiment->create_controller(spec.name);
    }
  } catch (const gs::ConfigError&) {
  } catch (const gs::PluginError&) {
  } catch (...) {
    gs::fuzz::unexpected_exception("gs::Experiment::parse");
  }
  return 0;
}
