#include "gainsched/plant_derivatives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "gainsched/own_solver_plant.hpp"

namespace gs {
namespace {

std::size_t columns_of(const Plant& plant, DifferentiatedVariable variable) {
  switch (variable) {
    case DifferentiatedVariable::states:
      return plant.state_count();
    case DifferentiatedVariable::inputs:
      return plant.input_count();
    case DifferentiatedVariable::disturbances:
      return plant.disturbance_count();
  }
  return 0;
}

struct Range {
  double reference;
  double lower;
  double upper;
};

Range range_of(const Plant& plant, DifferentiatedVariable variable, std::size_t k) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  switch (variable) {
    case DifferentiatedVariable::states: {
      const StateInfo& info = plant.states()[k];
      return {info.initial, info.lower, info.upper};
    }
    case DifferentiatedVariable::inputs: {
      const InputInfo& info = plant.inputs()[k];
      return {info.nominal, info.lower, info.upper};
    }
    case DifferentiatedVariable::disturbances:
      return {plant.disturbances()[k].nominal, -inf, inf};
  }
  return {0.0, -inf, inf};
}

void check_sizes(const Plant& plant, std::size_t columns, std::span<const double> x,
                 const PlantInputs& held, std::span<double> jacobian, std::span<double> scratch) {
  const std::size_t n = plant.state_count();
  if (x.size() != n || held.inputs.size() != plant.input_count() ||
      held.disturbances.size() != plant.disturbance_count() ||
      held.parameters.size() != plant.parameter_count())
    throw Error(fmt::format(
        "plant derivatives: got {} states, {} inputs, {} disturbances and {} parameters for a "
        "plant with {}, {}, {} and {}",
        x.size(), held.inputs.size(), held.disturbances.size(), held.parameters.size(), n,
        plant.input_count(), plant.disturbance_count(), plant.parameter_count()));
  if (jacobian.size() != n * columns)
    throw Error(fmt::format("plant derivatives: a {} x {} Jacobian needs {} entries, got {}", n,
                            columns, n * columns, jacobian.size()));
  if (scratch.size() < derivative_scratch_size(plant))
    throw Error(fmt::format("plant derivatives: scratch of {} doubles, {} needed", scratch.size(),
                            derivative_scratch_size(plant)));
}

}  // namespace

std::size_t derivative_scratch_size(const Plant& plant) {
  return 3 * plant.state_count() +
         std::max({plant.state_count(), plant.input_count(), plant.disturbance_count()});
}

void difference_jacobian(const Plant& plant, DifferentiatedVariable with_respect_to, double t,
                         std::span<const double> x, const PlantInputs& held,
                         std::span<double> jacobian, std::span<double> scratch) {
  const std::size_t n = plant.state_count();
  const std::size_t m = columns_of(plant, with_respect_to);
  check_sizes(plant, m, x, held, jacobian, scratch);
  const std::span<double> at_center = scratch.subspan(0, n);
  const std::span<double> first = scratch.subspan(n, n);
  const std::span<double> second = scratch.subspan(2 * n, n);
  std::span<const double> original = x;
  if (with_respect_to == DifferentiatedVariable::inputs)
    original = held.inputs;
  else if (with_respect_to == DifferentiatedVariable::disturbances)
    original = held.disturbances;
  const std::span<double> moved = scratch.subspan(3 * n, m);
  std::copy(original.begin(), original.end(), moved.begin());

  PlantInputs moved_held = held;
  std::span<const double> moved_x = x;
  if (with_respect_to == DifferentiatedVariable::states)
    moved_x = moved;
  else if (with_respect_to == DifferentiatedVariable::inputs)
    moved_held.inputs = moved;
  else
    moved_held.disturbances = moved;

  const double step = std::cbrt(std::numeric_limits<double>::epsilon());
  bool have_center = false;
  for (std::size_t k = 0; k < m; ++k) {
    const Range range = range_of(plant, with_respect_to, k);
    double scale = std::max(std::abs(original[k]), std::abs(range.reference));
    if (scale == 0.0)
      scale = 1.0;
    const double h = step * scale;
    const auto evaluate = [&](double offset, std::span<double> out) {
      moved[k] = original[k] + offset;
      plant.derivatives(t, moved_x, moved_held, out);
      moved[k] = original[k];
    };
    if (original[k] - h >= range.lower && original[k] + h <= range.upper) {
      evaluate(h, first);
      evaluate(-h, second);
      for (std::size_t i = 0; i < n; ++i)
        jacobian[i + k * n] = (first[i] - second[i]) / (2.0 * h);
    } else {
      if (!have_center) {
        plant.derivatives(t, x, held, at_center);
        have_center = true;
      }
      const double sign = original[k] - h < range.lower ? 1.0 : -1.0;  // step into the range
      evaluate(sign * h, first);
      evaluate(sign * 2.0 * h, second);
      for (std::size_t i = 0; i < n; ++i)
        jacobian[i + k * n] = sign * (-3.0 * at_center[i] + 4.0 * first[i] - second[i]) / (2.0 * h);
    }
  }
}

void state_jacobian(const Plant& plant, double t, std::span<const double> x,
                    const PlantInputs& held, std::span<double> dfdx, std::span<double> scratch) {
  if (plant.has_jacobian()) {
    check_sizes(plant, plant.state_count(), x, held, dfdx, scratch);
    plant.jacobian(t, x, held, dfdx);
  } else {
    difference_jacobian(plant, DifferentiatedVariable::states, t, x, held, dfdx, scratch);
  }
}

void input_jacobian(const Plant& plant, double t, std::span<const double> x,
                    const PlantInputs& held, std::span<double> dfdu, std::span<double> scratch) {
  if (plant.has_input_jacobian()) {
    check_sizes(plant, plant.input_count(), x, held, dfdu, scratch);
    plant.input_jacobian(t, x, held, dfdu);
  } else {
    difference_jacobian(plant, DifferentiatedVariable::inputs, t, x, held, dfdu, scratch);
  }
}

void disturbance_jacobian(const Plant& plant, double t, std::span<const double> x,
                          const PlantInputs& held, std::span<double> dfdd,
                          std::span<double> scratch) {
  difference_jacobian(plant, DifferentiatedVariable::disturbances, t, x, held, dfdd, scratch);
}

std::string nonfinite_rate(const Plant& plant, std::span<const double> x, const PlantInputs& held,
                           std::span<double> rates) {
  std::fill(rates.begin(), rates.end(), 0.0);
  if (!missing_derivatives_reason(plant).empty())
    return "";  // a plant with its own solver answers NaN by design
  try {
    plant.derivatives(0.0, x, held, rates);
  } catch (...) {
    std::fill(rates.begin(), rates.end(), 0.0);
    return "";
  }
  for (std::size_t i = 0; i < rates.size(); ++i) {
    if (!std::isfinite(rates[i]))
      return fmt::format("dx/dt of state '{}' is {}", plant.states()[i].name, rates[i]);
  }
  return "";
}

}  // namespace gs
