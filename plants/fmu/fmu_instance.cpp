#include "fmu_instance.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs::fmu {
namespace {

const char* status_name(fmi2::Status status) {
  switch (status) {
    case fmi2::OK:
      return "OK";
    case fmi2::Warning:
      return "Warning";
    case fmi2::Discard:
      return "Discard";
    case fmi2::Error:
      return "Error";
    case fmi2::Fatal:
      return "Fatal";
    case fmi2::Pending:
      return "Pending";
  }
  return "unknown";
}

// The FMI logger: a printf-style message formatted on the stack (it may come from inside
// derivatives(), which must not allocate), kept for refusals and written to stderr, the
// framework's log, never to stdout, where results go.
void log_message(fmi2::ComponentEnvironment environment, fmi2::String instance, fmi2::Status status,
                 fmi2::String category, fmi2::String message, ...) {
  auto* sink = static_cast<LogSink*>(environment);
  std::array<char, 512> text{};
  va_list arguments;
  va_start(arguments, message);
  std::vsnprintf(text.data(), text.size(), message ? message : "", arguments);
  va_end(arguments);
  if (sink == nullptr) {
    std::fprintf(stderr, "fmu %s: %s: %s: %s\n", instance ? instance : "?", status_name(status),
                 category ? category : "", text.data());
    return;
  }
  sink->last_message = text;
  // An FMU that fails in a training fails again at every retried step: a few lines say it.
  if (++sink->messages > LogSink::kShown)
    return;
  std::fprintf(stderr, "fmu %s (%.*s): %s: %s: %s%s\n", instance ? instance : "?",
               static_cast<int>(sink->fmu.size()), sink->fmu.data(), status_name(status),
               category ? category : "", text.data(),
               sink->messages == LogSink::kShown
                   ? " (further messages of this instance are not shown)"
                   : "");
}

void* allocate(std::size_t count, std::size_t size) {
  return std::calloc(count, size);
}

}  // namespace

fmi2::Component instantiate(const InstanceLayout& layout, fmi2::Type type, LogSink& sink,
                            fmi2::CallbackFunctions& callbacks) {
  sink.fmu = layout.fmu;
  callbacks = {log_message, allocate, std::free, nullptr, &sink};
  fmi2::Component component = layout.functions->instantiate("gainsched", type, layout.guid.c_str(),
                                                            layout.resource_uri.c_str(), &callbacks,
                                                            fmi2::kFalse, fmi2::kFalse);
  if (component == nullptr) {
    throw ConfigError(
        fmt::format("FMU '{}': fmi2Instantiate returned no instance ({}, GUID '{}' from its "
                    "modelDescription.xml); the FMU said: '{}'",
                    layout.fmu, type == fmi2::ModelExchange ? "Model Exchange" : "Co-Simulation",
                    layout.guid, sink.last_message.data()));
  }
  return component;
}

FmuInstance::FmuInstance(const InstanceLayout& layout, std::span<const double> parameters)
    : layout_(layout),
      fmi_(*layout.functions),
      parameters_(parameters.begin(), parameters.end()),
      fmu_states_(layout.states.size()),
      fmu_rates_(layout.states.size()),
      input_values_(layout.inputs.size()) {
  component_ = instantiate(layout_, fmi2::ModelExchange, log_, callbacks_);
  if (!initialize(parameters_)) {
    fmi_.free_instance(component_);
    throw ConfigError(
        fmt::format("FMU '{}': initialisation failed (fmi2SetupExperiment, "
                    "fmi2EnterInitializationMode, fmi2ExitInitializationMode or the "
                    "event iteration); the FMU said: '{}'",
                    layout_.fmu, log_.last_message.data()));
  }
}

FmuInstance::~FmuInstance() {
  fmi_.free_instance(component_);
}

bool FmuInstance::initialize(std::span<const double> parameters) noexcept {
  usable_ = false;
  if (!layout_.parameters.empty() &&
      !fmi2::usable(fmi_.set_real(component_, layout_.parameters.data(), layout_.parameters.size(),
                                  parameters.data())))
    return false;
  if (!fmi2::usable(fmi_.setup_experiment(component_, fmi2::kFalse, 0.0, 0.0, fmi2::kFalse, 0.0)) ||
      !fmi2::usable(fmi_.enter_initialization_mode(component_)) ||
      !fmi2::usable(fmi_.exit_initialization_mode(component_)))
    return false;
  // Event iteration at the start (FMI 2.0, 3.2.3); a plant without events ends it at once.
  fmi2::EventInfo event{};
  event.new_discrete_states_needed = fmi2::kTrue;
  for (int round = 0; event.new_discrete_states_needed && round < 100; ++round) {
    if (!fmi2::usable(fmi_.new_discrete_states(component_, &event)) || event.terminate_simulation)
      return false;
  }
  if (event.new_discrete_states_needed ||
      !fmi2::usable(fmi_.enter_continuous_time_mode(component_)))
    return false;
  std::copy(parameters.begin(), parameters.end(), parameters_.begin());
  usable_ = true;
  return true;
}

bool FmuInstance::prepare(double t, std::span<const double> x, const PlantInputs& held) noexcept {
  // Fixed parameters can only be set before initialisation: new values mean a fresh start.
  const bool same_parameters = std::equal(
      held.parameters.begin(), held.parameters.end(), parameters_.begin(), parameters_.end(),
      [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; });
  if (!usable_ || !same_parameters) {
    if (!fmi2::usable(fmi_.reset(component_)) || !initialize(held.parameters))
      return false;
  }
  const std::size_t inputs = held.inputs.size();
  std::copy(held.inputs.begin(), held.inputs.end(), input_values_.begin());
  std::copy(held.disturbances.begin(), held.disturbances.end(),
            input_values_.begin() + static_cast<std::ptrdiff_t>(inputs));
  for (std::size_t i = 0; i < x.size(); ++i)
    fmu_states_[layout_.state_of_plant[i]] = x[i];
  const bool ok =
      fmi2::usable(fmi_.set_time(component_, t)) &&
      (input_values_.empty() ||
       fmi2::usable(fmi_.set_real(component_, layout_.inputs.data(), layout_.inputs.size(),
                                  input_values_.data()))) &&
      fmi2::usable(fmi_.set_continuous_states(component_, fmu_states_.data(), fmu_states_.size()));
  usable_ = ok;
  return ok;
}

bool FmuInstance::derivatives(double t, std::span<const double> x, const PlantInputs& held,
                              std::span<double> dxdt) noexcept {
  if (!prepare(t, x, held) ||
      !fmi2::usable(fmi_.get_derivatives(component_, fmu_rates_.data(), fmu_rates_.size()))) {
    usable_ = false;
    return false;
  }
  for (std::size_t i = 0; i < dxdt.size(); ++i)
    dxdt[i] = fmu_rates_[layout_.state_of_plant[i]];
  return true;
}

bool FmuInstance::directional(std::span<const fmi2::ValueReference> knowns,
                              std::span<double> columns) noexcept {
  const std::size_t rows = layout_.derivatives.size();
  const double seed = 1.0;
  for (std::size_t k = 0; k < knowns.size(); ++k) {
    if (!fmi2::usable(fmi_.get_directional_derivative(component_, layout_.derivatives.data(), rows,
                                                      &knowns[k], 1, &seed, fmu_rates_.data()))) {
      usable_ = false;
      return false;
    }
    for (std::size_t i = 0; i < rows; ++i)
      columns[i + k * rows] = fmu_rates_[layout_.state_of_plant[i]];
  }
  return true;
}

bool FmuInstance::state_jacobian(double t, std::span<const double> x, const PlantInputs& held,
                                 std::span<double> dfdx) noexcept {
  if (!prepare(t, x, held))
    return false;
  // Column k is the derivative with respect to plant state k, FMU state state_of_plant[k].
  const std::size_t n = layout_.states.size();
  for (std::size_t k = 0; k < n; ++k) {
    const fmi2::ValueReference known = layout_.states[layout_.state_of_plant[k]];
    if (!directional({&known, 1}, dfdx.subspan(k * n, n)))
      return false;
  }
  return true;
}

bool FmuInstance::input_jacobian(double t, std::span<const double> x, const PlantInputs& held,
                                 std::span<double> dfdu) noexcept {
  if (!prepare(t, x, held))
    return false;
  return directional(std::span(layout_.inputs).first(held.inputs.size()), dfdu);
}

}  // namespace gs::fmu
