#include "augmented_model.hpp"

#include <limits>
#include <utility>

namespace gs::estimators {

AugmentedModel::AugmentedModel(const Plant& model, std::vector<EstimatedVariable> estimated,
                               std::vector<double> disturbances, std::vector<double> parameters)
    : model_(model),
      estimated_(std::move(estimated)),
      disturbances_(std::move(disturbances)),
      parameters_(std::move(parameters)) {
  for (const auto& s : model.states())
    declare_state(s);
  for (const auto& u : model.inputs())
    declare_input(u);
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  for (const auto& e : estimated_) {
    const bool disturbance = e.kind == EstimatedVariable::Kind::disturbance;
    const auto& name =
        disturbance ? model.disturbances()[e.index].name : model.parameters()[e.index].name;
    const auto& unit =
        disturbance ? model.disturbances()[e.index].unit : model.parameters()[e.index].unit;
    declare_input({.name = name,
                   .unit = unit,
                   .description = "estimated",
                   .lower = -kInfinity,
                   .upper = kInfinity,
                   .nominal = disturbance ? disturbances_[e.index] : parameters_[e.index]});
  }
}

PlantInputs AugmentedModel::substituted(const PlantInputs& held) const {
  const std::size_t m = model_.input_count();
  for (std::size_t i = 0; i < estimated_.size(); ++i) {
    const auto& e = estimated_[i];
    auto& target = e.kind == EstimatedVariable::Kind::disturbance ? disturbances_ : parameters_;
    target[e.index] = held.inputs[m + i];
  }
  return {held.inputs.first(m), disturbances_, parameters_};
}

void AugmentedModel::derivatives(double t, std::span<const double> x, const PlantInputs& held,
                                 std::span<double> dxdt) const {
  model_.derivatives(t, x, substituted(held), dxdt);
}

void AugmentedModel::jacobian(double t, std::span<const double> x, const PlantInputs& held,
                              std::span<double> dfdx_column_major) const {
  model_.jacobian(t, x, substituted(held), dfdx_column_major);
}

}  // namespace gs::estimators
