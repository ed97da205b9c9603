#include "gainsched/own_solver_plant.hpp"

namespace gs {

OwnSolverPlant::OwnSolverPlant() = default;
OwnSolverPlant::~OwnSolverPlant() = default;

std::unique_ptr<Integrator> own_integrator_of(const Plant& plant,
                                              const IntegratorSettings& settings) {
  const auto* own = dynamic_cast<const OwnSolverPlant*>(&plant);
  return own && own->has_own_solver() ? own->own_integrator(settings) : nullptr;
}

std::string missing_derivatives_reason(const Plant& plant) {
  const auto* own = dynamic_cast<const OwnSolverPlant*>(&plant);
  if (own == nullptr || !own->has_own_solver())
    return {};
  return own->own_solver_reason();
}

}  // namespace gs
