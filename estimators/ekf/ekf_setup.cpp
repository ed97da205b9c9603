#include "ekf_setup.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/loop_settings.hpp"
#include "gainsched/plant.hpp"

namespace gs::estimators {

double EkfSetup::model_value(std::size_t i) const {
  const auto& e = estimated[i];
  return e.kind == EstimatedVariable::Kind::disturbance ? disturbances[e.index]
                                                        : parameters[e.index];
}

namespace {

std::vector<std::string> state_names(const Plant& plant, std::span<const std::size_t> indices) {
  std::vector<std::string> names;
  for (std::size_t i : indices)
    names.push_back(plant.states()[i].name);
  return names;
}

std::vector<std::string> names_of(const auto& infos) {
  std::vector<std::string> names;
  for (const auto& info : infos)
    names.push_back(info.name);
  return names;
}

std::optional<std::size_t> find_name(const std::vector<std::string>& names,
                                     const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    return std::nullopt;
  return static_cast<std::size_t>(it - names.begin());
}

// `parameters:` replaces values of the nominal model (plant.parameters) the filter predicts with,
// as nmpc's does: a filter told the true plant is the filter of an experiment whose
// plant.parameters are those values.
void read_model_parameters(const ConfigNode& settings, const Plant& plant, EkfSetup& setup) {
  const auto node = settings.find("parameters");
  if (!node)
    return;
  const auto names = names_of(plant.parameters());
  if (!node->is_map())
    node->fail_expected(
        fmt::format("a map of parameter values by name ({})", fmt::join(names, ", ")));
  for (const auto& [name, value] : node->entries()) {
    const auto i = find_name(names, name);
    if (!i) {
      const std::string nearest = nearest_name(name, names);
      value.fail(fmt::format("'{}' is not one of the plant's parameters{} ({})", name,
                             nearest.empty() ? "" : fmt::format(" (did you mean '{}'?)", nearest),
                             fmt::join(names, ", ")));
    }
    const ParameterInfo& info = plant.parameters()[*i];
    const double v = value.as_double();
    if (!std::isfinite(v) || v < info.lower || v > info.upper) {
      value.fail(
          fmt::format("parameter '{}' = {} is outside its range [{}, {}] declared by the plant",
                      name, v, info.lower, info.upper));
    }
    setup.parameters[*i] = v;
  }
  if (!node->keys().empty())
    setup.model = fmt::format("parameters: {}", fmt::join(node->keys(), ", "));
}

void read_augmented(const ConfigNode& settings, const Plant& plant, EkfSetup& setup) {
  const auto node = settings.find("augment");
  if (!node)
    return;
  const auto disturbances = names_of(plant.disturbances());
  const auto parameters = names_of(plant.parameters());
  if (!node->is_sequence())
    node->fail_expected("a list of plant disturbances or parameters, e.g. [Caf]");
  for (std::size_t i = 0; i < node->size(); ++i) {
    const auto item = node->at(i);
    const std::string name = item.as_string();
    if (find_name(setup.names, name))
      item.fail(fmt::format("'{}' is estimated twice", name));
    if (const auto d = find_name(disturbances, name)) {
      setup.estimated.push_back({EstimatedVariable::Kind::disturbance, *d});
    } else if (const auto p = find_name(parameters, name)) {
      setup.estimated.push_back({EstimatedVariable::Kind::parameter, *p});
    } else {
      item.fail(fmt::format(
          "'{}' is neither a disturbance nor a parameter of the plant (disturbances: {}; "
          "parameters: {})",
          name, disturbances.empty() ? "none" : fmt::format("{}", fmt::join(disturbances, ", ")),
          parameters.empty() ? "none" : fmt::format("{}", fmt::join(parameters, ", "))));
    }
    setup.names.push_back(name);
  }
}

void read_output_disturbances(const ConfigNode& settings, const Plant& plant, EkfSetup& setup) {
  setup.bias.assign(setup.measured.size(), 0);
  const auto node = settings.find("output_disturbances");
  if (!node)
    return;
  if (!node->is_sequence())
    node->fail_expected("a list of measured states, e.g. [T]");
  const auto measured = state_names(plant, setup.measured);
  for (std::size_t i = 0; i < node->size(); ++i) {
    const auto item = node->at(i);
    const std::string name = item.as_string();
    const auto j = find_name(measured, name);
    if (!j) {
      item.fail(fmt::format("'{}' is not a measured state (measured: {})", name,
                            fmt::join(measured, ", ")));
    }
    if (setup.bias[*j] != 0)
      item.fail(fmt::format("'{}' has an output disturbance twice", name));
    setup.bias[*j] = setup.names.size();
    setup.names.push_back(name + "_bias");
  }
}

/// `key: {name: std, ...}` over `names`, into `values` (defaults already there).
void read_stds(const ConfigNode& settings, std::string_view key,
               const std::vector<std::string>& names, std::vector<double>& values,
               bool zero_allowed) {
  const auto node = settings.find(key);
  if (!node)
    return;
  if (!node->is_map())
    node->fail_expected(
        fmt::format("a map of standard deviations by name ({})", fmt::join(names, ", ")));
  for (const auto& [name, value] : node->entries()) {
    const auto i = find_name(names, name);
    if (!i)
      value.fail(fmt::format("'{}' is not one of {}", name, fmt::join(names, ", ")));
    const double v = value.as_double();
    if (!(std::isfinite(v) && (zero_allowed ? v >= 0.0 : v > 0.0)))
      value.fail_expected(zero_allowed ? "a finite standard deviation >= 0"
                                       : "a finite standard deviation > 0");
    values[*i] = v;
  }
}

// A variable's size for the defaults: its operating value, at least 1 (a state at 0, a bias).
double magnitude(double value) {
  return std::max(std::abs(value), 1.0);
}

}  // namespace

EkfSetup read_ekf_setup(const EstimatorArgs& args) {
  const ConfigNode& settings = args.settings;
  settings.allow_only({"augment", "output_disturbances", "process_noise", "measurement_noise",
                       "initial_std", "observability", "parameters"});
  const Plant& plant = args.plant;
  const LoopSettings* loop = args.loop_settings;
  EkfSetup setup;
  setup.states = plant.state_count();
  setup.inputs = plant.input_count();
  setup.names = names_of(plant.states());
  setup.disturbances = plant.nominal_disturbances();
  setup.parameters =
      loop && !loop->parameters.empty() ? loop->parameters : plant.default_parameters();
  read_model_parameters(settings, plant, setup);
  setup.operating_state =
      loop && !loop->initial_state.empty() ? loop->initial_state : plant.default_initial_state();
  setup.operating_inputs =
      loop && !loop->initial_inputs.empty() ? loop->initial_inputs : plant.nominal_inputs();
  setup.dt = args.loop.dt > 0.0 ? args.loop.dt : (loop ? loop->dt : 0.0);
  if (!(setup.dt > 0.0))
    throw ConfigError(fmt::format("ekf: the control interval dt = {} is not positive", setup.dt));
  if (args.integrator)
    setup.integrator = *args.integrator;

  const MeasurementModel& y = args.measurements;
  if (y.size() == 0)
    throw ConfigError("ekf: nothing is measured (the measurement model lists no state)");
  if (y.noise_std.size() != y.size()) {
    throw ConfigError(
        fmt::format("ekf: the measurement model has {} measured states but {} noise "
                    "standard deviations",
                    y.size(), y.noise_std.size()));
  }
  for (std::size_t i : y.states) {
    if (i >= setup.states) {
      throw ConfigError(
          fmt::format("ekf: measured state index {} is not a state of the plant "
                      "({} states)",
                      i, setup.states));
    }
  }
  setup.measured = y.states;

  read_augmented(settings, plant, setup);
  read_output_disturbances(settings, plant, setup);

  // Defaults from what is declared: the loop's noise where it enters the state, the sensors'
  // noise, and otherwise fractions of each variable's size at the operating point.
  const std::size_t n = setup.states;
  const MeasurementModel loop_noise =
      loop ? measure_every_state(plant, loop->noise) : MeasurementModel{};
  const bool noise_enters = loop && loop->noise.enters_state;
  setup.process_std.resize(setup.size());
  setup.initial_std.resize(setup.size());
  for (std::size_t i = 0; i < setup.size(); ++i) {
    double value = 0.0;
    if (i < n)
      value = setup.operating_state[i];
    else if (i < n + setup.augmented())
      value = setup.model_value(i - n);
    const double size = magnitude(value);
    if (i < n) {
      const double entering = noise_enters ? loop_noise.noise_std[i] : 0.0;
      setup.process_std[i] = std::max(entering, 1e-4 * size);
      setup.initial_std[i] = 1e-2 * size;
    } else {
      setup.process_std[i] = 1e-2 * size;
      setup.initial_std[i] = 1e-1 * size;
    }
  }
  setup.measurement_std.resize(y.size());
  for (std::size_t j = 0; j < y.size(); ++j) {
    setup.measurement_std[j] =
        std::max(y.noise_std[j], 1e-3 * magnitude(setup.operating_state[y.states[j]]));
  }
  read_stds(settings, "process_noise", setup.names, setup.process_std, true);
  read_stds(settings, "initial_std", setup.names, setup.initial_std, true);
  read_stds(settings, "measurement_noise", state_names(plant, setup.measured),
            setup.measurement_std, false);

  if (const auto node = settings.find("observability")) {
    const std::string choice = node->as_choice({"refuse", "warn", "off"});
    setup.observability = choice == "refuse" ? ObservabilityCheck::refuse
                          : choice == "warn" ? ObservabilityCheck::warn
                                             : ObservabilityCheck::off;
  }
  return setup;
}

}  // namespace gs::estimators
