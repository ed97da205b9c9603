// The extended Kalman filter on the plant plugin's own model (docs/plugins.md#the-ekf-estimator).
//
// The estimate is z = [x, theta, b]: the plant's states, the disturbances and parameters named
// in `augment` (random walks), and an output bias per measured state in `output_disturbances`
// (random walks, added to the measurement). Over one interval x and its sensitivities come from
// the variational equations of the plant with theta as extra inputs (IntervalSensitivities over
// AugmentedModel), so F = [[Phi, Gamma_theta, 0], [0, I, 0], [0, 0, I]] is the exact Jacobian of
// the discretised model; then P = F P F' + Q. The update is the textbook one with y = H z + v,
// H selecting the measured states and their biases.

#include <cmath>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "augmented_model.hpp"
#include "ekf_setup.hpp"
#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/estimator.hpp"
#include "gainsched/optimal_control/interval_sensitivities.hpp"
#include "gainsched/plugin.hpp"

namespace gs::estimators {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

class Ekf final : public Estimator {
 public:
  explicit Ekf(const EstimatorArgs& args)
      : Ekf(args.plant, std::make_shared<const EkfSetup>(read_ekf_setup(args))) {
    check_observability(args.settings);
  }

  std::unique_ptr<Estimator> clone() const override {
    auto copy = std::make_unique<Ekf>(plant_, setup_);
    copy->z_ = z_;
    copy->p_ = p_;
    copy->warnings_ = warnings_;
    return copy;
  }

  const std::vector<std::string>& variable_names() const override { return setup_->names; }

  void reset(std::span<const double> x0, std::uint64_t /*seed: nothing is drawn*/) override {
    const auto& s = *setup_;
    if (x0.size() != s.states) {
      throw Error(
          fmt::format("ekf: reset() got {} initial states, the plant has {}", x0.size(), s.states));
    }
    for (std::size_t i = 0; i < s.states; ++i)
      z_[static_cast<Index>(i)] = x0[i];
    for (std::size_t i = 0; i < s.augmented(); ++i)
      z_[static_cast<Index>(s.states + i)] = s.model_value(i);
    for (Index i = static_cast<Index>(s.states + s.augmented()); i < z_.size(); ++i)
      z_[i] = 0.0;
    p_.setZero();
    for (std::size_t i = 0; i < s.size(); ++i)
      p_(static_cast<Index>(i), static_cast<Index>(i)) = s.initial_std[i] * s.initial_std[i];
    sensitivities_->reset();
  }

  void predict(double t, std::span<const double> inputs) override {
    linearise(t, inputs);
    const Index n = static_cast<Index>(setup_->states);
    z_.head(n) = next_state_;
    fp_.noalias() = f_.lazyProduct(p_);
    p_.noalias() = fp_.lazyProduct(f_.transpose());
    p_.diagonal() += q_;
    symmetrise();
  }

  void update(std::span<const double> measured) override {
    const auto& s = *setup_;
    for (std::size_t j = 0; j < s.measured.size(); ++j) {
      double predicted = z_[static_cast<Index>(s.measured[j])];
      if (s.bias[j] != 0)
        predicted += z_[static_cast<Index>(s.bias[j])];
      innovation_[static_cast<Index>(j)] = measured[j] - predicted;
    }
    hp_.noalias() = h_.lazyProduct(p_);
    s_.noalias() = hp_.lazyProduct(h_.transpose());
    s_.diagonal() += r_;
    llt_.compute(s_);
    // gain' = S^-1 H P, column by column (a vector solve allocates nothing).
    gain_t_ = hp_;
    for (Index c = 0; c < gain_t_.cols(); ++c) {
      Eigen::Ref<VectorXd> column = gain_t_.col(c);
      llt_.solveInPlace(column);
    }
    z_.noalias() += gain_t_.transpose().lazyProduct(innovation_);
    p_.noalias() -= gain_t_.transpose().lazyProduct(hp_);
    symmetrise();
    ++updates_;
  }

  std::span<const double> estimate() const override {
    return {z_.data(), static_cast<std::size_t>(z_.size())};
  }
  std::span<const double> covariance() const override {
    return {p_.data(), static_cast<std::size_t>(p_.size())};
  }

  nlohmann::json statistics() const override {
    nlohmann::json out = {{"updates", updates_}, {"model", setup_->model}};
    if (!warnings_.empty())
      out["warnings"] = warnings_;
    return out;
  }

  // For clone() and the constructor above: a fresh model and integrator over a shared setup.
  Ekf(const Plant& plant, std::shared_ptr<const EkfSetup> setup)
      : plant_(plant), setup_(std::move(setup)) {
    const auto& s = *setup_;
    const Index n = static_cast<Index>(s.states);
    const Index size = static_cast<Index>(s.size());
    const Index measured = static_cast<Index>(s.measured.size());
    model_ = std::make_unique<AugmentedModel>(plant_, s.estimated, s.disturbances, s.parameters);
    sensitivities_ = std::make_unique<IntervalSensitivities>(*model_, s.integrator);
    held_inputs_.assign(s.inputs + s.augmented(), 0.0);
    x_.assign(s.states, 0.0);
    phi_.assign(s.states * s.states, 0.0);
    gamma_.assign(s.states * (s.inputs + s.augmented()), 0.0);
    z_ = VectorXd::Zero(size);
    next_state_ = VectorXd::Zero(n);
    p_ = MatrixXd::Zero(size, size);
    fp_ = MatrixXd::Zero(size, size);
    f_ = MatrixXd::Identity(size, size);
    q_ = VectorXd::Zero(size);
    for (Index i = 0; i < size; ++i)
      q_[i] =
          s.process_std[static_cast<std::size_t>(i)] * s.process_std[static_cast<std::size_t>(i)];
    h_ = MatrixXd::Zero(measured, size);
    r_ = VectorXd::Zero(measured);
    for (Index j = 0; j < measured; ++j) {
      const auto sj = static_cast<std::size_t>(j);
      h_(j, static_cast<Index>(s.measured[sj])) = 1.0;
      if (s.bias[sj] != 0)
        h_(j, static_cast<Index>(s.bias[sj])) = 1.0;
      r_[j] = s.measurement_std[sj] * s.measurement_std[sj];
    }
    hp_ = MatrixXd::Zero(measured, size);
    gain_t_ = MatrixXd::Zero(measured, size);
    s_ = MatrixXd::Zero(measured, measured);
    innovation_ = VectorXd::Zero(measured);
    llt_ = Eigen::LLT<MatrixXd>(measured);
    reset(s.operating_state, 0);
  }

 private:
  // F at the current estimate over [t, t + dt] with `inputs` held, and the predicted state.
  void linearise(double t, std::span<const double> inputs) {
    const auto& s = *setup_;
    const std::size_t n = s.states;
    std::copy_n(inputs.begin(), s.inputs, held_inputs_.begin());
    for (std::size_t i = 0; i < s.augmented(); ++i)
      held_inputs_[s.inputs + i] = z_[static_cast<Index>(n + i)];
    for (std::size_t i = 0; i < n; ++i)
      x_[i] = z_[static_cast<Index>(i)];
    sensitivities_->advance(PlantInputs{held_inputs_, {}, {}}, t, s.dt, x_, phi_, gamma_);
    for (std::size_t i = 0; i < n; ++i)
      next_state_[static_cast<Index>(i)] = x_[i];
    const Index ni = static_cast<Index>(n);
    f_.topLeftCorner(ni, ni) = Eigen::Map<const MatrixXd>(phi_.data(), ni, ni);
    f_.block(0, ni, ni, static_cast<Index>(s.augmented())) =
        Eigen::Map<const MatrixXd>(gamma_.data(), ni, static_cast<Index>(s.inputs + s.augmented()))
            .rightCols(static_cast<Index>(s.augmented()));
  }

  void symmetrise() {
    for (Index c = 0; c < p_.cols(); ++c) {
      for (Index r = 0; r < c; ++r) {
        const double mean = 0.5 * (p_(r, c) + p_(c, r));
        p_(r, c) = mean;
        p_(c, r) = mean;
      }
    }
  }

  // The rank of the observability matrix [H; H F; ...; H F^(N-1)] of the augmented model
  // linearised at the loop's initial state and inputs, each variable scaled by its size there
  // (so the rank test does not depend on units).
  void check_observability(const ConfigNode& settings) {
    const auto& s = *setup_;
    if (s.observability == ObservabilityCheck::off)
      return;
    linearise(0.0, s.operating_inputs);
    const Index size = static_cast<Index>(s.size());
    VectorXd scale(size);
    for (Index i = 0; i < size; ++i) {
      const auto si = static_cast<std::size_t>(i);
      const double value = si < s.states                   ? s.operating_state[si]
                           : si < s.states + s.augmented() ? s.model_value(si - s.states)
                                                           : 0.0;
      scale[i] = std::max(std::abs(value), 1.0);
    }
    const MatrixXd scaled_f = scale.cwiseInverse().asDiagonal() * f_ * scale.asDiagonal();
    const MatrixXd scaled_h = h_ * scale.asDiagonal();
    MatrixXd observability(h_.rows() * size, size);
    MatrixXd block = scaled_h;
    for (Index k = 0; k < size; ++k) {
      observability.middleRows(k * h_.rows(), h_.rows()) = block;
      block = block * scaled_f;
    }
    const Eigen::JacobiSVD<MatrixXd> svd(observability, Eigen::ComputeFullV);
    const VectorXd& sigma = svd.singularValues();
    const double tolerance = 1e-9 * std::max(sigma[0], 1e-300);
    std::vector<std::string> directions;
    for (Index k = 0; k < size; ++k) {
      if (k < sigma.size() && sigma[k] > tolerance)
        continue;
      directions.push_back(describe_direction(svd.matrixV().col(k)));
    }
    reset(s.operating_state, 0);
    if (directions.empty())
      return;
    std::string measured;
    for (std::size_t j = 0; j < s.measured.size(); ++j)
      measured += (j > 0 ? ", " : "") + s.names[s.measured[j]];
    std::string listed;
    for (const auto& d : directions)
      listed += (listed.empty() ? "" : "; ") + d;
    const std::string message = fmt::format(
        "ekf: the estimated variables are not observable from the measured {} at the initial "
        "operating point (observability matrix of rank {} of {}); unobservable direction(s), in "
        "units of each variable's size there: {}",
        measured, static_cast<Index>(s.size()) - static_cast<Index>(directions.size()), s.size(),
        listed);
    if (s.observability == ObservabilityCheck::refuse) {
      settings.fail(message + " (measure more, estimate less, or set observability: warn)");
    }
    warnings_.push_back(message);
    std::fprintf(stderr, "warning: %s\n", message.c_str());
  }

  std::string describe_direction(const VectorXd& v) const {
    const double largest = v.cwiseAbs().maxCoeff();
    std::string text;
    for (Index i = 0; i < v.size(); ++i) {
      if (std::abs(v[i]) < 1e-3 * largest)
        continue;
      const double c = v[i] / largest;  // the largest component is +-1
      const std::string& name = setup_->names[static_cast<std::size_t>(i)];
      if (text.empty())
        text = fmt::format("{:.3g} {}", c, name);
      else
        text += fmt::format(" {} {:.3g} {}", c < 0 ? '-' : '+', std::abs(c), name);
    }
    return "[" + text + "]";
  }

  const Plant& plant_;
  std::shared_ptr<const EkfSetup> setup_;
  std::unique_ptr<AugmentedModel> model_;
  std::unique_ptr<IntervalSensitivities> sensitivities_;
  std::vector<double> held_inputs_, x_, phi_, gamma_;
  VectorXd z_, next_state_, q_, r_, innovation_;
  MatrixXd p_, fp_, f_, h_, hp_, gain_t_, s_;
  Eigen::LLT<MatrixXd> llt_;
  std::vector<std::string> warnings_;
  std::size_t updates_ = 0;
};

}  // namespace
}  // namespace gs::estimators

GAINSCHED_EXPORT_ESTIMATOR(gs::estimators::Ekf, "ekf", "1.0.0",
                           "extended Kalman filter on the plant's model, with augmented "
                           "disturbance, parameter and output-bias states")
