#pragma once
// An FMU's binary for this platform, loaded through the framework's SharedLibrary, with the FMI
// 2.0 functions a Model Exchange or Co-Simulation plant calls.

#include <filesystem>
#include <string>

#include "fmi2.hpp"
#include "gainsched/shared_library.hpp"

namespace gs::fmu {

/// The folder of binaries/ for this platform, as FMI 2.0 names it.
inline constexpr const char* kPlatform = "linux64";

/// Which of the FMU's interfaces the plant uses.
enum class FmuInterface { model_exchange, co_simulation };

struct Functions {
  fmi2::GetVersion get_version = nullptr;
  fmi2::Instantiate instantiate = nullptr;
  fmi2::FreeInstance free_instance = nullptr;
  fmi2::SetupExperiment setup_experiment = nullptr;
  fmi2::EnterInitializationMode enter_initialization_mode = nullptr;
  fmi2::ExitInitializationMode exit_initialization_mode = nullptr;
  fmi2::Reset reset = nullptr;
  fmi2::GetReal get_real = nullptr;
  fmi2::SetReal set_real = nullptr;
  // Model Exchange only.
  fmi2::NewDiscreteStates new_discrete_states = nullptr;
  fmi2::EnterContinuousTimeMode enter_continuous_time_mode = nullptr;
  fmi2::SetTime set_time = nullptr;
  fmi2::SetContinuousStates set_continuous_states = nullptr;
  fmi2::GetDerivatives get_derivatives = nullptr;
  /// Null unless the FMU declares providesDirectionalDerivative.
  fmi2::GetDirectionalDerivative get_directional_derivative = nullptr;
  // Co-Simulation only.
  fmi2::DoStep do_step = nullptr;
};

class FmuBinary {
 public:
  /// Loads binaries/linux64/<model_identifier>.so of the FMU unpacked in `folder`; throws
  /// ConfigError naming `fmu` when there is no binary for this platform, a function is missing or
  /// the binary is not FMI 2.0.
  FmuBinary(const std::filesystem::path& folder, const std::string& model_identifier,
            FmuInterface interface, bool directional_derivatives, const std::string& fmu);

  const Functions& functions() const { return functions_; }

 private:
  SharedLibrary library_;
  Functions functions_;
};

}  // namespace gs::fmu
