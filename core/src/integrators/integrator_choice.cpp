#include "gainsched/integrator_choice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>

#include "gainsched/config.hpp"
#include "gainsched/own_solver_plant.hpp"
#include "gainsched/plant_derivatives.hpp"
#include "integrators/backends.hpp"

namespace gs {

ModelIntegratorSettings parse_model_integrator_settings(const ConfigNode& node,
                                                        const IntegratorSettings& loop) {
  ModelIntegratorSettings model{true, loop};
  if (node.is_null())
    return model;
  if (node.is_scalar()) {
    node.as_choice({"auto"});
    return model;
  }
  if (!node.is_map())
    node.fail_expected("auto, or a mapping with keys method, rtol, atol, max_steps");
  node.allow_only({"method", "rtol", "atol", "max_steps"});
  const auto method = node.find("method");
  if (method && !(method->is_scalar() && method->as_string() == "auto")) {
    model.automatic = false;
    model.settings = parse_integrator_settings(node);
    return model;
  }
  detail::parse_integrator_tolerances(node, model.settings);
  return model;
}

namespace {

bool non_stiff_method(IntegrationMethod method) {
  return method != IntegrationMethod::cvode_bdf;
}

}  // namespace

IntegratorChoice choose_model_integrator(const Plant& plant, std::span<const double> x,
                                         const PlantInputs& held, double dt,
                                         const IntegratorSettings& loop,
                                         const ModelIntegratorSettings& model) {
  IntegratorChoice choice;
  choice.settings = model.settings;
  choice.automatic = model.automatic;
  const std::size_t n = plant.state_count();
  if (n > 0 && missing_derivatives_reason(plant).empty()) {
    std::vector<double> a(n * n, 0.0);
    std::vector<double> scratch(derivative_scratch_size(plant), 0.0);
    state_jacobian(plant, 0.0, x, held, a, scratch);
    if (std::all_of(a.begin(), a.end(), [](double v) { return std::isfinite(v); })) {
      const Eigen::Map<const Eigen::MatrixXd> jacobian(a.data(), static_cast<Eigen::Index>(n),
                                                       static_cast<Eigen::Index>(n));
      const Eigen::EigenSolver<Eigen::MatrixXd> eigen(jacobian, false);
      double largest_real = 0.0;
      double smallest_real = std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < eigen.eigenvalues().size(); ++i) {
        const auto lambda = eigen.eigenvalues()[i];
        choice.spectral_radius = std::max(choice.spectral_radius, std::abs(lambda));
        // An eigenvalue on the imaginary axis (an integrating state) has no time scale.
        const double re = std::abs(lambda.real());
        if (re > 1e-12 * std::max(1.0, std::abs(lambda))) {
          largest_real = std::max(largest_real, re);
          smallest_real = std::min(smallest_real, re);
        }
      }
      if (std::isfinite(smallest_real))
        choice.stiffness_ratio = largest_real / smallest_real;
    }
  }
  choice.explicit_step_floor = choice.spectral_radius * dt / kExplicitStabilityBoundary;
  choice.stiff = choice.explicit_step_floor > kStiffStepFloor;
  if (!model.automatic)
    return choice;
  if (choice.stiff) {
    choice.settings.method = IntegrationMethod::cvode_bdf;
  } else {
    choice.settings.method = non_stiff_method(loop.method) ? loop.method : IntegrationMethod::dp45;
  }
  return choice;
}

std::string describe(const IntegratorChoice& choice) {
  if (!choice.automatic)
    return fmt::format("{} (forced)", method_name(choice.settings.method));
  return fmt::format("{} (auto: rho dt / {} = {:.3g} explicit steps per interval, {} {})",
                     method_name(choice.settings.method), kExplicitStabilityBoundary,
                     choice.explicit_step_floor, choice.stiff ? "above" : "at most",
                     kStiffStepFloor);
}

}  // namespace gs
