#pragma once
// A plant that may bring its own solver: an FMI 2.0 Co-Simulation FMU advances its state over a
// control interval itself, with a solver and a state of its own, and has no derivatives to give.
//
// make_integrator() asks such a plant first: when has_own_solver(), own_integrator() is what every
// ClosedLoop (one per worker) runs, whatever integrator method the experiment names, and the
// plant's state vector is what that integrator reports. Everything that needs the derivatives
// (the steady-state and RGA analyses, the initial steady-state check) refuses or skips the plant
// instead. A plant without its own solver in its configuration is integrated like any other.

#include <memory>
#include <string>

#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"

namespace gs {

class OwnSolverPlant : public Plant {
 public:
  ~OwnSolverPlant() override;

  /// True when the plant advances itself (own_integrator()) and derivatives() gives nothing (NaN).
  virtual bool has_own_solver() const = 0;
  /// With has_own_solver(): the integrator for this plant, owning whatever solver state it needs
  /// (one per ClosedLoop, so never shared between threads). Throws ConfigError naming the plant
  /// when it cannot be made.
  virtual std::unique_ptr<Integrator> own_integrator(const IntegratorSettings& settings) const = 0;
  /// Why the plant has no derivatives ("an FMI 2.0 Co-Simulation FMU brings its own solver"), for
  /// the refusals of what needs them.
  virtual std::string own_solver_reason() const = 0;

 protected:
  OwnSolverPlant();
};

/// The plant's own integrator, or null when it has none (every plant but an OwnSolverPlant with
/// has_own_solver()). A look-up, for set-up code.
std::unique_ptr<Integrator> own_integrator_of(const Plant& plant,
                                              const IntegratorSettings& settings);
/// Empty when `plant` has derivatives; else why it has none (OwnSolverPlant::own_solver_reason).
std::string missing_derivatives_reason(const Plant& plant);

}  // namespace gs
