#include "gainsched/engine/design/local_model.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include "gainsched/error.hpp"
#include "gainsched/plant_derivatives.hpp"

namespace gs::design {
namespace {

constexpr double kOneThirdRise = 0.28346868942621073;  // 1 - exp(-1/3)
constexpr double kOneTauRise = 0.63212055882855767;    // 1 - exp(-1)
constexpr std::size_t kScanPoints = 2000;

/// The first t in [0, horizon] where y(t) reaches `level` (y rising from 0 towards it), by a scan
/// and bisection to rounding; the horizon when it never does.
double first_crossing(const std::function<double(double)>& y, double horizon, double level) {
  double low = 0.0;
  for (std::size_t k = 1; k <= kScanPoints; ++k) {
    const double t = horizon * static_cast<double>(k) / kScanPoints;
    if (y(t) >= level) {
      double high = t;
      for (int i = 0; i < 200 && high - low > 0.0; ++i) {
        const double mid = 0.5 * (low + high);
        if (mid <= low || mid >= high)
          break;
        (y(mid) >= level ? high : low) = mid;
      }
      return high;
    }
    low = t;
  }
  return horizon;
}

}  // namespace

const char* to_string(ResponseKind kind) {
  switch (kind) {
    case ResponseKind::self_regulating:
      return "self-regulating";
    case ResponseKind::integrating:
      return "integrating";
    case ResponseKind::none:
      return "none";
  }
  return "?";
}

LinearModel linearise(const Plant& plant, std::span<const double> state,
                      const OperatingConditions& conditions) {
  const std::size_t n = plant.state_count();
  const PlantInputs held{conditions.inputs, conditions.disturbances, conditions.parameters};
  std::vector<double> scratch(derivative_scratch_size(plant));
  LinearModel model;
  const auto rows = static_cast<Eigen::Index>(n);
  model.a.resize(rows, rows);
  model.b.resize(rows, static_cast<Eigen::Index>(plant.input_count()));
  model.bd.resize(rows, static_cast<Eigen::Index>(plant.disturbance_count()));
  // Eigen's default storage is column-major, the layout of plant_derivatives.hpp.
  state_jacobian(plant, 0.0, state, held,
                 {model.a.data(), static_cast<std::size_t>(model.a.size())}, scratch);
  input_jacobian(plant, 0.0, state, held,
                 {model.b.data(), static_cast<std::size_t>(model.b.size())}, scratch);
  if (model.bd.size() > 0) {
    disturbance_jacobian(plant, 0.0, state, held,
                         {model.bd.data(), static_cast<std::size_t>(model.bd.size())}, scratch);
  }
  return model;
}

UnitStepResponse linear_step_response(const LinearModel& model, std::size_t output,
                                      std::size_t input, double min_horizon) {
  const Eigen::Index n = model.a.rows();
  const Eigen::VectorXcd eigenvalues = model.a.eigenvalues();
  const double scale = 1.0 + model.a.cwiseAbs().maxCoeff();
  double slowest = 0.0;
  for (const auto& lambda : eigenvalues) {
    if (std::abs(lambda) <= 1e-10 * scale)
      continue;  // an integrator: no time constant
    if (lambda.real() > 1e-10 * scale) {
      throw Error(fmt::format(
          "the linear model is unstable (eigenvalue {:.6g}{:+.6g}i of A): it has no step "
          "response to fit",
          lambda.real(), lambda.imag()));
    }
    slowest = std::max(slowest, 1.0 / std::max(-lambda.real(), 1e-300));
  }
  // [[A, b], [0, 0]]: the top-right column of its exponential at t is the state's response to a
  // unit step of b, the top-left block exp(A t).
  auto augmented = std::make_shared<Eigen::MatrixXd>(Eigen::MatrixXd::Zero(n + 1, n + 1));
  augmented->topLeftCorner(n, n) = model.a;
  augmented->topRightCorner(n, 1) = model.b.col(static_cast<Eigen::Index>(input));
  const auto row = static_cast<Eigen::Index>(output);
  UnitStepResponse response;
  response.value = [augmented, row, n](double t) {
    const Eigen::MatrixXd e = (*augmented * t).exp();
    return e(row, n);
  };
  response.horizon = std::max(30.0 * slowest, min_horizon);
  const Eigen::MatrixXd e = (*augmented * response.horizon).exp();
  response.final_slope = e.row(row).head(n).dot(model.b.col(static_cast<Eigen::Index>(input)));
  return response;
}

UnitStepResponse nonlinear_step_response(const Plant& plant, const SteadyStateOptions& options,
                                         std::span<const double> state,
                                         const OperatingConditions& conditions, std::size_t output,
                                         std::size_t input, double step, double horizon,
                                         std::size_t samples) {
  if (samples < 2 || !(horizon > 0.0) || step == 0.0)
    throw Error("nonlinear_step_response: needs 2 or more samples, a positive horizon, a step");
  SteadyStateSolver solver(plant, options);
  OperatingConditions stepped = conditions;
  stepped.inputs[input] += step;
  auto values = std::make_shared<std::vector<double>>(samples + 1, 0.0);
  std::vector<double> x(state.begin(), state.end());
  const double interval = horizon / static_cast<double>(samples);
  for (std::size_t k = 1; k <= samples; ++k) {
    x = solver.respond(x, stepped, interval);
    (*values)[k] = (x[output] - state[output]) / step;
  }
  UnitStepResponse response;
  response.horizon = horizon;
  response.final_slope = ((*values)[samples] - (*values)[samples - 1]) / interval;
  response.value = [values, interval, samples](double t) {
    const double position = std::clamp(t / interval, 0.0, static_cast<double>(samples));
    const auto k = std::min(static_cast<std::size_t>(position), samples - 1);
    const double w = position - static_cast<double>(k);
    return (1.0 - w) * (*values)[k] + w * (*values)[k + 1];
  };
  return response;
}

ProcessModel fit_process_model(const UnitStepResponse& response) {
  const double horizon = response.horizon;
  const auto& y = response.value;
  double largest = 0.0;
  for (std::size_t k = 0; k <= 200; ++k)
    largest = std::max(largest, std::abs(y(horizon * static_cast<double>(k) / 200.0)));
  ProcessModel model;
  if (largest == 0.0 || !std::isfinite(largest))
    return model;
  const double final_value = y(horizon);
  std::function<double(double)> fitted;
  if (std::abs(response.final_slope) * horizon > 1e-6 * std::abs(final_value)) {
    model.kind = ResponseKind::integrating;
    model.gain = response.final_slope;
    model.dead_time = std::max(0.0, horizon - final_value / response.final_slope);
    fitted = [&model](double t) { return model.gain * std::max(0.0, t - model.dead_time); };
  } else {
    model.kind = ResponseKind::self_regulating;
    model.gain = final_value;
    // Fit the rising fractions of a response normalised to end at +1 (a negative gain flips it).
    const auto normalised = [&y, final_value](double t) { return y(t) / final_value; };
    const double t1 = first_crossing(normalised, horizon, kOneThirdRise);
    const double t2 = first_crossing(normalised, horizon, kOneTauRise);
    model.time_constant = 1.5 * (t2 - t1);
    model.dead_time = t2 - model.time_constant;
    if (model.dead_time < 0.0) {
      model.dead_time = 0.0;
      model.time_constant = t2;
    }
    fitted = [&model](double t) {
      return t <= model.dead_time
                 ? 0.0
                 : model.gain * (1.0 - std::exp(-(t - model.dead_time) / model.time_constant));
    };
  }
  // A dead time below 1e-12 of the horizon is what rounding leaves of none.
  if (model.dead_time < 1e-12 * horizon)
    model.dead_time = 0.0;
  double error = 0.0;
  for (std::size_t k = 0; k <= 400; ++k) {
    const double t = horizon * static_cast<double>(k) / 400.0;
    error = std::max(error, std::abs(y(t) - fitted(t)));
  }
  model.fit_error = error / largest;
  return model;
}

}  // namespace gs::design
