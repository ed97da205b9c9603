#pragma once
// The concrete integrators behind make_integrator(); private to the core library.

#include <cstddef>
#include <memory>
#include <span>

#include "gainsched/integrator.hpp"

namespace gs::detail {

std::unique_ptr<Integrator> make_cvode_integrator(const Plant& plant,
                                                  const IntegratorSettings& settings);
std::unique_ptr<Integrator> make_arkode_integrator(const Plant& plant,
                                                   const IntegratorSettings& settings);
std::unique_ptr<Integrator> make_dopri5_integrator(const Plant& plant,
                                                   const IntegratorSettings& settings);
std::unique_ptr<Integrator> make_dp45_integrator(const Plant& plant,
                                                 const IntegratorSettings& settings);

/// Refuses a state of the wrong size and a non-finite or negative interval. Callers own the state
/// vector, so a mismatch is a programming error rather than a numerical failure.
void check_advance_arguments(const Integrator& integrator, double t, double dt,
                             std::span<const double> x);

/// rtol, atol and max_steps of an `integrator:` mapping into `settings` (those absent kept), each
/// checked as parse_integrator_settings checks it.
void parse_integrator_tolerances(const ConfigNode& node, IntegratorSettings& settings);

/// True if every value is finite.
bool all_finite(std::span<const double> values);

}  // namespace gs::detail
