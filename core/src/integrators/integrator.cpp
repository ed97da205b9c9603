#include "gainsched/integrator.hpp"

#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/own_solver_plant.hpp"
#include "integrators/backends.hpp"

namespace gs {

namespace {

constexpr double kMinRelativeTolerance = 1e-14;

constexpr IntegrationMethod kMethods[] = {
    IntegrationMethod::cvode_bdf, IntegrationMethod::cvode_adams, IntegrationMethod::arkode_erk,
    IntegrationMethod::dopri5, IntegrationMethod::dp45};

// Settings built in code never pass through parse_integrator_settings, so the constructor checks
// them again; a zero tolerance would otherwise surface much later as an obscure solver flag.
void check_settings(const IntegratorSettings& settings) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(settings.rtol)) {
    throw ConfigError(
        fmt::format("integrator: rtol must be a positive number, got {}", settings.rtol));
  }
  if (!positive(settings.atol)) {
    throw ConfigError(
        fmt::format("integrator: atol must be a positive number, got {}", settings.atol));
  }
  if (settings.max_steps == 0) {
    throw ConfigError("integrator: max_steps must be a positive integer, got 0");
  }
}

double positive_double(const ConfigNode& node) {
  const double value = node.as_double();
  if (!(value > 0.0))
    node.fail_expected("a positive number");
  return value;
}

}  // namespace

std::string_view method_name(IntegrationMethod method) {
  switch (method) {
    case IntegrationMethod::cvode_bdf:
      return "cvode_bdf";
    case IntegrationMethod::cvode_adams:
      return "cvode_adams";
    case IntegrationMethod::arkode_erk:
      return "arkode_erk";
    case IntegrationMethod::dopri5:
      return "dopri5";
    case IntegrationMethod::dp45:
      return "dp45";
  }
  return "unknown";
}

std::vector<std::string> method_names() {
  std::vector<std::string> names;
  for (const auto method : kMethods)
    names.emplace_back(method_name(method));
  return names;
}

namespace {

// The method `node` names, refusing (and listing) any but method_name()'s of kMethods.
template <std::size_t... I>
std::string choose_method(const ConfigNode& node, std::index_sequence<I...> /*indices*/) {
  return node.as_choice({method_name(kMethods[I])...});
}

}  // namespace

namespace detail {

void parse_integrator_tolerances(const ConfigNode& node, IntegratorSettings& settings) {
  if (const auto rtol = node.find("rtol")) {
    settings.rtol = positive_double(*rtol);
    // A relative error of 100 % or more asks for no accuracy at all: a typo (1e8 for 1e-8).
    if (settings.rtol >= 1.0)
      rtol->fail(fmt::format("expected a relative tolerance below 1, found {}", settings.rtol));
    // Below a few ulps no step can meet it: the integrator would shrink its step to nothing and
    // report a misleading failure of the plant instead.
    if (settings.rtol < kMinRelativeTolerance) {
      rtol->fail(fmt::format(
          "expected a relative tolerance of at least {:g} (a few times the double precision "
          "{:.3g}), "
          "found {:g}",
          kMinRelativeTolerance, std::numeric_limits<double>::epsilon(), settings.rtol));
    }
  }
  if (const auto atol = node.find("atol"))
    settings.atol = positive_double(*atol);
  if (const auto max_steps = node.find("max_steps")) {
    settings.max_steps = max_steps->as_size();
    if (settings.max_steps == 0)
      max_steps->fail_expected("a positive integer");
  }
}

}  // namespace detail

IntegratorSettings parse_integrator_settings(const ConfigNode& node) {
  IntegratorSettings settings;
  // `integrator:` with nothing under it means "all defaults".
  if (node.is_null())
    return settings;
  if (!node.is_map())
    node.fail_expected("a mapping with keys method, rtol, atol, max_steps");
  node.allow_only({"method", "rtol", "atol", "max_steps"});

  if (const auto method = node.find("method")) {
    const std::string name =
        choose_method(*method, std::make_index_sequence<std::size(kMethods)>());
    for (const auto candidate : kMethods) {
      if (method_name(candidate) == name)
        settings.method = candidate;
    }
  }
  detail::parse_integrator_tolerances(node, settings);
  return settings;
}

Integrator::Integrator(const Plant& plant, const IntegratorSettings& settings)
    : plant_(plant), settings_(settings) {
  check_settings(settings_);
  if (plant_.state_count() == 0) {
    throw IntegrationError(
        fmt::format("{}: the plant has no states to integrate", method_name(settings_.method)));
  }
}

Integrator::~Integrator() = default;

void Integrator::reset() {}

void Integrator::fail(double t_start, double dt, double t_reached, std::span<const double> x,
                      const std::string& reason) const {
  std::string state;
  const auto& states = plant_.states();
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i > 0)
      state += ", ";
    const std::string name = i < states.size() ? states[i].name : fmt::format("x[{}]", i);
    state += fmt::format("{}={}", name, x[i]);
  }
  throw IntegrationError(
      fmt::format("{}: integration over [{}, {}] stopped at t = {} with state {}: {}",
                  method_name(settings_.method), t_start, t_start + dt, t_reached, state, reason));
}

std::unique_ptr<Integrator> make_integrator(const Plant& plant,
                                            const IntegratorSettings& settings) {
  if (auto own = own_integrator_of(plant, settings))
    return own;
  switch (settings.method) {
    case IntegrationMethod::cvode_bdf:
    case IntegrationMethod::cvode_adams:
      return detail::make_cvode_integrator(plant, settings);
    case IntegrationMethod::arkode_erk:
      return detail::make_arkode_integrator(plant, settings);
    case IntegrationMethod::dopri5:
      return detail::make_dopri5_integrator(plant, settings);
    case IntegrationMethod::dp45:
      return detail::make_dp45_integrator(plant, settings);
  }
  throw std::invalid_argument("make_integrator: unknown integration method");
}

namespace detail {

void check_advance_arguments(const Integrator& integrator, double t, double dt,
                             std::span<const double> x) {
  const auto name = method_name(integrator.settings().method);
  if (x.size() != integrator.plant().state_count()) {
    throw std::invalid_argument(fmt::format("{}: state has {} values, the plant has {} states",
                                            name, x.size(), integrator.plant().state_count()));
  }
  if (!std::isfinite(t) || !std::isfinite(dt) || dt < 0.0) {
    throw std::invalid_argument(
        fmt::format("{}: cannot integrate from t = {} over dt = {}", name, t, dt));
  }
}

bool all_finite(std::span<const double> values) {
  for (const double v : values) {
    if (!std::isfinite(v))
      return false;
  }
  return true;
}

}  // namespace detail
}  // namespace gs
