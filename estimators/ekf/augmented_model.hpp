#pragma once
// The plant with the disturbances and parameters an EKF estimates turned into inputs: the
// variational equations then give their sensitivities (dx_{k+1}/dtheta) with those of the real
// inputs, in one integration. States and real inputs are the plant's own, in order; the
// estimated variables follow the real inputs. The held disturbances and parameters it substitutes
// into are work buffers (mutable), so each estimator owns its own instance.

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "gainsched/plant.hpp"

namespace gs::estimators {

/// Where an estimated variable goes in the plant's model.
struct EstimatedVariable {
  enum class Kind { disturbance, parameter } kind = Kind::disturbance;
  std::size_t index = 0;
};

class AugmentedModel final : public Plant {
 public:
  /// `model` must outlive this object; `disturbances` and `parameters` are the values the
  /// variables not estimated keep.
  AugmentedModel(const Plant& model, std::vector<EstimatedVariable> estimated,
                 std::vector<double> disturbances, std::vector<double> parameters);

  std::size_t model_inputs() const { return model_.input_count(); }

  void derivatives(double t, std::span<const double> x, const PlantInputs& held,
                   std::span<double> dxdt) const override;
  std::string_view time_unit() const override { return model_.time_unit(); }
  bool has_jacobian() const override { return model_.has_jacobian(); }
  void jacobian(double t, std::span<const double> x, const PlantInputs& held,
                std::span<double> dfdx_column_major) const override;

 private:
  /// The model's inputs for `held` (whose inputs are [u, theta]).
  PlantInputs substituted(const PlantInputs& held) const;

  const Plant& model_;
  std::vector<EstimatedVariable> estimated_;
  mutable std::vector<double> disturbances_;
  mutable std::vector<double> parameters_;
};

}  // namespace gs::estimators
