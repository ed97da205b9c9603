#pragma once
// One control interval of a plant with its sensitivities: x(t + dt) and
//   Phi = dx(t + dt)/dx(t) (n x n),  Gamma = dx(t + dt)/du (n x m),
// from the variational equations integrated with the framework's integrators (the ones the
// shooting solver and the real-time iteration integrate). This is the exact discretisation of the
// linearised plant along the trajectory, which an extended Kalman filter propagates its
// covariance with. advance() allocates nothing; one object is not thread-safe.

#include <memory>
#include <span>

#include "gainsched/integrator.hpp"
#include "gainsched/plant.hpp"

namespace gs {

class IntervalSensitivities {
 public:
  /// `model` must outlive the object. ConfigError when the model has no derivatives.
  IntervalSensitivities(const Plant& model, const IntegratorSettings& settings);
  ~IntervalSensitivities();
  IntervalSensitivities(const IntervalSensitivities&) = delete;
  IntervalSensitivities& operator=(const IntervalSensitivities&) = delete;

  /// Replaces x (the state at t) by the state at t + dt with `held` constant, and writes Phi and
  /// Gamma, column-major. Throws IntegrationError as the integrators do.
  void advance(const PlantInputs& held, double t, double dt, std::span<double> x,
               std::span<double> phi, std::span<double> gamma);
  /// Forgets what the integrator carries between intervals (Integrator::reset()).
  void reset();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gs
