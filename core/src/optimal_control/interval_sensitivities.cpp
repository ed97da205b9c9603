#include "gainsched/optimal_control/interval_sensitivities.hpp"

#include <algorithm>
#include <vector>

#include "gainsched/optimal_control/shooting_solver.hpp"
#include "optimal_control/variational_system.hpp"

namespace gs {

struct IntervalSensitivities::Impl {
  explicit Impl(const Plant& model, const IntegratorSettings& settings)
      : system(model), integrator(make_integrator(system, settings)), z(system.augmented_size()) {}
  detail::VariationalSystem system;
  std::unique_ptr<Integrator> integrator;
  std::vector<double> z;
};

IntervalSensitivities::IntervalSensitivities(const Plant& model,
                                             const IntegratorSettings& settings) {
  refuse_without_derivatives(model);
  impl_ = std::make_unique<Impl>(model, settings);
}

IntervalSensitivities::~IntervalSensitivities() = default;

void IntervalSensitivities::advance(const PlantInputs& held, double t, double dt,
                                    std::span<double> x, std::span<double> phi,
                                    std::span<double> gamma) {
  auto& z = impl_->z;
  const std::size_t n = impl_->system.model_states();
  impl_->system.start(x, z);
  impl_->integrator->advance(held, t, dt, z);
  std::copy_n(z.begin(), n, x.begin());
  std::copy_n(z.begin() + static_cast<std::ptrdiff_t>(n), n * n, phi.begin());
  std::copy_n(z.begin() + static_cast<std::ptrdiff_t>(n + n * n), gamma.size(), gamma.begin());
}

void IntervalSensitivities::reset() {
  impl_->integrator->reset();
}

}  // namespace gs
