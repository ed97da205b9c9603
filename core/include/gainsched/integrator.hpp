#pragma once
// Integrators advance a plant over one control interval with its inputs held constant.
//
// An Integrator object owns its solver memory (SUNDIALS or Boost.Odeint work vectors) sized for
// one plant at construction, and reuses it for every interval: advance() allocates nothing.
// It is not thread-safe; each episode worker owns one.
//
// An integrator may carry what it learnt in one interval into the next (dp45 carries its step
// size), which makes an interval's result depend on the intervals before it. reset() forgets all
// of that; whoever runs episodes calls it at the start of each one (ClosedLoop does, for every
// sub-episode), so that a result depends on its episode alone and never on which worker ran what.
// See docs/performance.md for the speed and accuracy of each method.

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gainsched/plant.hpp"

namespace gs {

class ConfigNode;

enum class IntegrationMethod {
  cvode_bdf,    ///< SUNDIALS CVODE, BDF with Newton iteration and a dense linear solver (stiff)
  cvode_adams,  ///< SUNDIALS CVODE, Adams-Moulton with fixed-point iteration (non-stiff)
  arkode_erk,   ///< SUNDIALS ARKODE ERKStep, adaptive explicit Runge-Kutta (default table)
  dopri5,       ///< Boost.Odeint controlled Dormand-Prince 5(4), error-controlled steps
  dp45,  ///< Dormand-Prince 5(4) written out (FSAL, PI step control, step size carried between
         ///< intervals until reset()): the fastest method for non-stiff plants
};

struct IntegratorSettings {
  IntegrationMethod method = IntegrationMethod::cvode_bdf;
  double rtol = 1e-8;
  double atol = 1e-8;
  std::size_t max_steps = 50000;  ///< internal steps allowed per control interval
};

/// The YAML name of a method ("cvode_bdf", "cvode_adams", "arkode_erk", "dopri5", "dp45").
std::string_view method_name(IntegrationMethod method);
/// All method names, in declaration order.
std::vector<std::string> method_names();

/// Reads `integrator: {method, rtol, atol, max_steps}`; every key is optional.
IntegratorSettings parse_integrator_settings(const ConfigNode& node);

class Integrator {
 public:
  virtual ~Integrator();

  /// Replaces x (the state at t) by the state at t + dt, with `held` constant over the interval.
  /// Throws IntegrationError naming the method, the time reached and the state there.
  virtual void advance(const PlantInputs& held, double t, double dt, std::span<double> x) = 0;

  /// Forgets everything carried over from earlier intervals (a step size, a history), so the next
  /// advance() behaves as on a new integrator. The default does nothing: the SUNDIALS and
  /// Boost.Odeint methods restart at every interval anyway.
  virtual void reset();

  const IntegratorSettings& settings() const { return settings_; }
  const Plant& plant() const { return plant_; }

 protected:
  Integrator(const Plant& plant, const IntegratorSettings& settings);
  /// Builds the IntegrationError message: method, interval, time reached, state there, reason.
  [[noreturn]] void fail(double t_start, double dt, double t_reached, std::span<const double> x,
                         const std::string& reason) const;

 private:
  const Plant& plant_;
  IntegratorSettings settings_;
};

/// An integrator for `plant` (which must outlive it) with the given settings.
std::unique_ptr<Integrator> make_integrator(const Plant& plant, const IntegratorSettings& settings);

}  // namespace gs
