#pragma once
// The `nmpc` controller's `mode: real_time` (alias `rti`): one Gauss-Newton SQP step per control
// interval by gs::RealTimeIteration (gainsched/optimal_control/real_time_iteration.hpp), with
// the preparation of the next step done after this step's input is decided (docs/mpc.md#modes).
//
// Step k: feedback on the problem prepared at the end of step k-1 (the measured state and
// u_{k-1} enter the QP's dx_0; a changed setpoint or bound only refactorises); the first move is
// applied; then the plan is shifted and the next problem prepared (integration with
// sensitivities, the QP's factorisation). A feedback whose step moved an input by more than
// `step_threshold` of its range (a setpoint step, the linearisation far from the solution) is
// followed by up to `extra_iterations` more within the step: on the paper's CSTR one step per
// interval after the setpoint steps walks over the maximum of Cb(Tc) (docs/mpc.md#modes). The
// first step of a sub-episode has no plan: from u_{k-1} and the measurement everywhere, it
// iterates up to `initial_iterations` times, until an input step is below `tolerance` of its
// range. A failed feedback applies the previous plan's input for this step
// (u_{k-1} before any plan) and counts as a failure; a failed preparation makes the next step
// start cold. Both are counted, neither throws. The limits in force are a sub-episode's
// (use_limits at its start; one RealTimeIteration per distinct list, phase_constraints.hpp).
// A held input (`held_inputs`) has lower = upper = its value in every stage of the QP and its
// value in the guess, as the converged mode's.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <exception>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/observation.hpp"
#include "gainsched/optimal_control/real_time_iteration.hpp"
#include "gainsched/plant.hpp"
#include "phase_constraints.hpp"

namespace gs::plugins {

struct RealTimeModeSettings {
  /// SQP steps at most at a sub-episode's first step (no plan yet).
  std::size_t initial_iterations = 10;
  /// Further SQP steps at most within a step whose first moved an input by more than
  /// step_threshold of its range; 0: one step per interval whatever happens (pure RTI).
  std::size_t extra_iterations = 4;
  double step_threshold = 0.01;
};

class RealTimeMode {
 public:
  RealTimeMode(const Plant& plant, const ShootingSettings& settings,
               std::span<const double> disturbances, std::span<const double> parameters,
               const RealTimeModeSettings& mode,
               std::span<const std::pair<std::size_t, double>> held_inputs = {})
      : plant_(plant),
        settings_(settings),
        disturbances_(disturbances.begin(), disturbances.end()),
        parameters_(parameters.begin(), parameters.end()),
        held_inputs_(held_inputs.begin(), held_inputs.end()),
        solvers_(plannable_constraints(settings.constraints),
                 [this](const std::vector<Constraint>& limits) { return make(limits); }),
        rti_(&solvers_.loop_solver()),
        initial_iterations_(mode.initial_iterations),
        extra_iterations_(mode.extra_iterations),
        step_threshold_(mode.step_threshold),
        tolerance_(settings.tolerance),
        dt_(settings.dt) {
    for (auto* sample :
         {&solve_ms_, &feedback_ms_, &preparation_ms_, &integration_ms_, &qp_preparation_ms_})
      sample->reserve(4096);
  }

  void reset() { has_plan_ = false; }

  /// At a sub-episode's start: plan within `constraints` (SubEpisode::constraints) from now on.
  void use_limits(std::span<const Constraint> constraints) {
    rti_ = &solvers_.for_limits(
        constraints, [this](const std::vector<Constraint>& limits) { return make(limits); });
  }

  /// The model's disturbances (one row, held over the horizon) and parameters from now on: an
  /// estimate's (estimated_model.hpp). This step's feedback is on the problem prepared before;
  /// its further iterations and the next preparation use them.
  void use_model(std::span<const double> disturbances, std::span<const double> parameters) {
    const std::size_t nd = disturbances.size();
    for (std::size_t j = 0; j < rti_->horizon(); ++j) {
      std::copy(disturbances.begin(), disturbances.end(),
                rti_->disturbances().begin() + static_cast<std::ptrdiff_t>(j * nd));
    }
    std::copy(parameters.begin(), parameters.end(), rti_->parameters().begin());
  }

  /// Writes u_k into `inputs`, planned from the state `x` (the measured or the estimated state).
  /// `write_setpoints(rows, ahead)` fills the rows of the setpoints seen `ahead` steps after
  /// this one (0 now, 1 for the prepared next step).
  template <class WriteSetpoints>
  void compute(const Observation& observation, std::span<const double> x, std::span<double> inputs,
               WriteSetpoints&& write_setpoints) {
    using Clock = std::chrono::steady_clock;
    const auto started = Clock::now();
    const auto before = observation.previous_inputs();
    std::copy(x.begin(), x.end(), rti_->initial_state().begin());
    std::copy(before.begin(), before.end(), rti_->previous_inputs().begin());
    write_setpoints(rti_->setpoints(), 0);
    status_ = 0;
    std::size_t iterations = 0;
    double feedback_seconds = 0.0;
    try {
      if (has_plan_) {
        RealTimeFeedback result = rti_->feedback();
        note(result);
        iterations = 1;
        // A step that moved an input far was taken on a linearisation far from the solution
        // (after a setpoint step, say): iterate again from it, within this step.
        while (iterations <= extra_iterations_ && result.input_step > step_threshold_) {
          rti_->prepare();
          result = rti_->feedback();
          note(result);
          ++iterations;
        }
      } else {
        rti_->start_time() = observation.time();
        rti_->guess_constant();
        hold_inputs(rti_->inputs());
        for (std::size_t i = 0; i < initial_iterations_; ++i) {
          rti_->prepare();
          const RealTimeFeedback result = rti_->feedback();
          note(result);
          ++iterations;
          if (result.input_step <= tolerance_)
            break;
        }
      }
      feedback_seconds = std::chrono::duration<double>(Clock::now() - started).count();
      const auto first = rti_->inputs().first(inputs.size());
      std::copy(first.begin(), first.end(), inputs.begin());
      if (active_slacks_ > 0)
        ++slack_steps_;
    } catch (const std::exception&) {
      ++failures_;
      status_ = 3;
      // The guess: the previous plan shifted to this step, or u_{k-1} before any plan.
      if (has_plan_) {
        const auto first = rti_->inputs().first(inputs.size());
        std::copy(first.begin(), first.end(), inputs.begin());
      } else {
        std::copy(before.begin(), before.end(), inputs.begin());
      }
      has_plan_ = false;
    }
    iterations_ += iterations;
    signals_[0] = static_cast<double>(status_);
    signals_[1] = static_cast<double>(iterations);
    // The preparation of step k+1, after u_k is decided.
    const auto preparing = Clock::now();
    if (status_ != 3) {
      try {
        std::copy(inputs.begin(), inputs.end(), rti_->previous_inputs().begin());
        rti_->start_time() = observation.time() + dt_;
        write_setpoints(rti_->setpoints(), 1);
        rti_->shift();
        rti_->prepare();
        has_plan_ = true;
        integration_ms_.push_back(1e3 * rti_->timings().integration);
        qp_preparation_ms_.push_back(1e3 * rti_->timings().qp_preparation);
      } catch (const std::exception&) {
        ++preparation_failures_;
        has_plan_ = false;
      }
    }
    const auto done = Clock::now();
    feedback_ms_.push_back(1e3 * feedback_seconds);
    preparation_ms_.push_back(1e3 * std::chrono::duration<double>(done - preparing).count());
    solve_ms_.push_back(1e3 * std::chrono::duration<double>(done - started).count());
  }

  std::span<const double> signals() const { return signals_; }

  /// Counts and samples (gainsched/engine/loop/controller_statistics.hpp): `solve_time_ms` is a
  /// whole step's work (feedback and preparation), comparable with the converged mode's.
  nlohmann::json statistics() const {
    nlohmann::json counts = {{"solves", solve_ms_.size()},
                             {"failures", failures_},
                             {"preparation_failures", preparation_failures_},
                             {"iterations", iterations_},
                             {"qp_iterations", qp_iterations_},
                             {"qp_iteration_limit", qp_iteration_limit_},
                             {"refactorisations", refactorisations_},
                             {"solve_time_ms", solve_ms_},
                             {"feedback_time_ms", feedback_ms_},
                             {"preparation_time_ms", preparation_ms_},
                             {"integration_time_ms", integration_ms_},
                             {"qp_preparation_time_ms", qp_preparation_ms_}};
    // Only with declared constraints, as the converged mode's.
    if (!settings_.constraints.empty() || solvers_.any_limits()) {
      counts["slack_active_steps"] = slack_steps_;
      counts["penalty_rounds"] = penalty_rounds_;
    }
    return counts;
  }

 private:
  void note(const RealTimeFeedback& result) {
    qp_iterations_ += result.qp_iterations;
    penalty_rounds_ += rti_->penalties().rounds;
    active_slacks_ = rti_->penalties().active_slacks;
    if (result.refactorised)
      ++refactorisations_;
    if (result.qp_status == StagewiseQpStatus::iteration_limit) {
      ++qp_iteration_limit_;
      status_ = 1;
    }
  }

  // A real-time iteration of the settings' problem within `limits` (plannable_constraints).
  std::unique_ptr<RealTimeIteration> make(const std::vector<Constraint>& limits) const {
    ShootingSettings settings = settings_;
    settings.constraints = limits;
    auto rti = std::make_unique<RealTimeIteration>(plant_, std::move(settings));
    std::copy(parameters_.begin(), parameters_.end(), rti->parameters().begin());
    const std::size_t nd = plant_.disturbance_count();
    for (std::size_t j = 0; j < rti->horizon(); ++j) {
      std::copy(disturbances_.begin(), disturbances_.end(),
                rti->disturbances().begin() + static_cast<std::ptrdiff_t>(j * nd));
    }
    hold_inputs(rti->input_lower());
    hold_inputs(rti->input_upper());
    return rti;
  }

  // `held_inputs` at their values in every stage of `rows` (the plan or its bounds): a held
  // input's bounds are lower = upper = its value, and the guess starts there, so that the
  // plan and the applied input keep it whatever u_{k-1} was.
  void hold_inputs(std::span<double> rows) const {
    const std::size_t m = plant_.input_count();
    for (std::size_t j = 0; j < rows.size() / m; ++j) {
      for (const auto& [i, value] : held_inputs_)
        rows[j * m + i] = value;
    }
  }

  const Plant& plant_;
  ShootingSettings settings_;
  std::vector<double> disturbances_, parameters_;
  std::vector<std::pair<std::size_t, double>> held_inputs_;  ///< (input index, value)
  PhaseSolvers<RealTimeIteration> solvers_;
  RealTimeIteration* rti_;  ///< the one of the limits in force
  std::size_t initial_iterations_;
  std::size_t extra_iterations_;
  double step_threshold_;
  double tolerance_;
  double dt_;
  bool has_plan_ = false;
  int status_ = 0;
  std::size_t failures_ = 0, preparation_failures_ = 0, iterations_ = 0, qp_iterations_ = 0,
              qp_iteration_limit_ = 0, refactorisations_ = 0, penalty_rounds_ = 0, slack_steps_ = 0;
  std::size_t active_slacks_ = 0;  ///< of the last feedback
  std::vector<double> solve_ms_, feedback_ms_, preparation_ms_, integration_ms_, qp_preparation_ms_;
  double signals_[2] = {0.0, 0.0};
};

}  // namespace gs::plugins
