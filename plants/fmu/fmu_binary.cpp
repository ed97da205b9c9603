#include "fmu_binary.hpp"

#include <algorithm>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/error.hpp"

namespace gs::fmu {
namespace {

namespace fs = std::filesystem;

// What binaries/ holds, for the refusal of an FMU without a binary for this platform.
std::string binaries_present(const fs::path& folder) {
  std::vector<std::string> found;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(folder / "binaries", ec), end; !ec && it != end;
       it.increment(ec)) {
    if (it->is_regular_file())
      found.push_back(fs::relative(it->path(), folder).string());
  }
  std::sort(found.begin(), found.end());
  return found.empty() ? "none" : fmt::format("{}", fmt::join(found, ", "));
}

SharedLibrary open_binary(const fs::path& folder, const std::string& model_identifier,
                          const std::string& fmu) {
  const fs::path relative = fs::path("binaries") / kPlatform / (model_identifier + ".so");
  if (!fs::is_regular_file(folder / relative)) {
    throw ConfigError(
        fmt::format("FMU '{}' has no binary for this platform: expected '{}' "
                    "(modelIdentifier '{}'), the archive holds: {}",
                    fmu, relative.string(), model_identifier, binaries_present(folder)));
  }
  try {
    return SharedLibrary(folder / relative);
  } catch (const Error& e) {
    throw ConfigError(fmt::format("FMU '{}': its binary '{}' cannot be loaded: {}", fmu,
                                  relative.string(), e.what()));
  }
}

}  // namespace

FmuBinary::FmuBinary(const fs::path& folder, const std::string& model_identifier,
                     FmuInterface interface, bool directional_derivatives, const std::string& fmu)
    : library_(open_binary(folder, model_identifier, fmu)) {
  const auto bind = [&](auto& function, std::string_view name) {
    // FMI 2.0 binaries export the functions under their plain names (no FMI2_FUNCTION_PREFIX).
    void* address = library_.symbol(std::string(name));
    if (address == nullptr) {
      throw ConfigError(
          fmt::format("FMU '{}': its binary exports no '{}', which FMI 2.0 Model "
                      "Exchange requires",
                      fmu, name));
    }
    function = reinterpret_cast<std::remove_reference_t<decltype(function)>>(address);
  };
  bind(functions_.get_version, "fmi2GetVersion");
  bind(functions_.instantiate, "fmi2Instantiate");
  bind(functions_.free_instance, "fmi2FreeInstance");
  bind(functions_.setup_experiment, "fmi2SetupExperiment");
  bind(functions_.enter_initialization_mode, "fmi2EnterInitializationMode");
  bind(functions_.exit_initialization_mode, "fmi2ExitInitializationMode");
  bind(functions_.reset, "fmi2Reset");
  bind(functions_.get_real, "fmi2GetReal");
  bind(functions_.set_real, "fmi2SetReal");
  if (interface == FmuInterface::model_exchange) {
    bind(functions_.new_discrete_states, "fmi2NewDiscreteStates");
    bind(functions_.enter_continuous_time_mode, "fmi2EnterContinuousTimeMode");
    bind(functions_.set_time, "fmi2SetTime");
    bind(functions_.set_continuous_states, "fmi2SetContinuousStates");
    bind(functions_.get_derivatives, "fmi2GetDerivatives");
  } else {
    bind(functions_.do_step, "fmi2DoStep");
  }
  if (directional_derivatives)
    bind(functions_.get_directional_derivative, "fmi2GetDirectionalDerivative");
  const char* version = functions_.get_version();
  if (version == nullptr || std::string_view(version) != "2.0") {
    throw ConfigError(
        fmt::format("FMU '{}': its binary implements FMI version '{}', expected "
                    "'2.0'",
                    fmu, version ? version : "(null)"));
  }
}

}  // namespace gs::fmu
