#pragma once
// The part of the FMI 2.0 C API this plugin calls, declared from the standard's text (FMI 2.0.4,
// section 2.1: fmi2TypesPlatform.h and fmi2FunctionTypes.h) rather than copied from its headers.
// Only the types and function signatures are needed: the functions are looked up by name in the
// FMU's binary.

#include <cstddef>

namespace gs::fmi2 {

using Component = void*;
using ComponentEnvironment = void*;
using ValueReference = unsigned int;
using Real = double;
using Boolean = int;
using String = const char*;

inline constexpr Boolean kTrue = 1;
inline constexpr Boolean kFalse = 0;

enum Status : int { OK = 0, Warning = 1, Discard = 2, Error = 3, Fatal = 4, Pending = 5 };
enum Type : int { ModelExchange = 0, CoSimulation = 1 };

using CallbackLogger = void (*)(ComponentEnvironment, String instance_name, Status status,
                                String category, String message, ...);
using CallbackAllocateMemory = void* (*)(std::size_t count, std::size_t size);
using CallbackFreeMemory = void (*)(void* object);
using StepFinished = void (*)(ComponentEnvironment, Status);

struct CallbackFunctions {
  CallbackLogger logger;
  CallbackAllocateMemory allocate_memory;
  CallbackFreeMemory free_memory;
  StepFinished step_finished;
  ComponentEnvironment component_environment;
};

struct EventInfo {
  Boolean new_discrete_states_needed;
  Boolean terminate_simulation;
  Boolean nominals_of_continuous_states_changed;
  Boolean values_of_continuous_states_changed;
  Boolean next_event_time_defined;
  Real next_event_time;
};

using GetVersion = const char* (*)();
using Instantiate = Component (*)(String instance_name, Type type, String guid,
                                  String resource_location, const CallbackFunctions* functions,
                                  Boolean visible, Boolean logging_on);
using FreeInstance = void (*)(Component);
using SetupExperiment = Status (*)(Component, Boolean tolerance_defined, Real tolerance,
                                   Real start_time, Boolean stop_time_defined, Real stop_time);
using EnterInitializationMode = Status (*)(Component);
using ExitInitializationMode = Status (*)(Component);
using Reset = Status (*)(Component);
using GetReal = Status (*)(Component, const ValueReference[], std::size_t, Real[]);
using SetReal = Status (*)(Component, const ValueReference[], std::size_t, const Real[]);
using GetDirectionalDerivative = Status (*)(Component, const ValueReference unknowns[],
                                            std::size_t unknown_count,
                                            const ValueReference knowns[], std::size_t known_count,
                                            const Real known_seeds[], Real unknown_values[]);
// Model Exchange.
using NewDiscreteStates = Status (*)(Component, EventInfo*);
using EnterContinuousTimeMode = Status (*)(Component);
using SetTime = Status (*)(Component, Real);
using SetContinuousStates = Status (*)(Component, const Real[], std::size_t);
using GetDerivatives = Status (*)(Component, Real[], std::size_t);
// Co-Simulation.
using DoStep = Status (*)(Component, Real current_communication_point, Real communication_step_size,
                          Boolean no_set_state_prior_to_current_point);

/// A status at which the instance's results can be used (OK or Warning).
inline bool usable(Status status) {
  return status == OK || status == Warning;
}

}  // namespace gs::fmi2
