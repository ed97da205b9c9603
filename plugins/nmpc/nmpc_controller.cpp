// Nonlinear model predictive control over the plant plugin's own model (docs/mpc.md).
//
// At every step: direct multiple shooting over `horizon` intervals from the measured state,
// solved by Ipopt (gs::ShootingSolver), warm-started from the previous plan shifted by one step;
// the first move is applied. The objective is the loop's own cost, so the score compares with
// every other controller's. A solve that fails or hits a limit applies the previous plan's input
// for this step (the previous inputs before any plan), and is counted.
//
// settings (all optional):
//   horizon: 20               control intervals N
//   control_horizon: N        free moves M <= N; later intervals hold the last
//   preview: false            true: the sub-episode's future setpoints; false: r_k held
//   terminal_weight: 1        weight of the tracking error at the horizon's end
//   state_bounds: false       keep predicted states in the plant's declared ranges
//   max_iterations: 100       Ipopt's max_iter
//   tolerance: 1e-8           Ipopt's tol
//   max_solve_time: 0         Ipopt's max_cpu_time, seconds (0: none; a hit is timing-dependent)
//   hessian: auto             Gauss-Newton, the exact Hessian for a solve where it does not
//                             converge; or exact, gauss_newton, limited_memory (L-BFGS)
//   integrator: auto          the model's integrator: auto (the default) chooses from the plant
//                             (gainsched/integrator_choice.hpp), {method: ...} forces one
//   terminal_cost: none       none, lqr (P of the LQR at the steady-state target), or a number c
//                             (P = c Q); with lqr or c, the target and its terms are added
//   target_input_weight: {}   rho_i of (u_i - u_s,i)^2 per input (default: loop.cost.input_change)
//   target_branch: best       where the setpoint has several steady states: best (the one whose
//                             horizon problem from the current state costs least) or nearest (the
//                             one nearest the last target or the measured state: the plant's
//                             branch)
//   held_inputs: {name: v}    inputs the NMPC does not move: held at v in the plan and the target
//                             (both modes)
//   disturbances: {name: v}   the model's disturbances (default: their nominal values)
//   parameters: {name: v}     the model's parameters (default: the experiment's values)
//   mode: converged           or real_time (alias rti): one Gauss-Newton SQP step per interval
//                             by the stage-wise QP (real_time_mode.hpp), Ipopt not used
//   initial_iterations: 10    real_time: SQP steps at most at a sub-episode's first step
//   extra_iterations: 4       real_time: more SQP steps at most in a step whose first moved an
//   step_threshold: 0.01      input by more than this fraction of its range (0: pure RTI)
//   hard_constraints: penalty  hard state limits as slacks with an exact L1 penalty, or exact
//   constraint_penalty: 1e4    that L1 weight, per unit of a slack and node
//   soft_constraint_penalty: 100  soft limits' weight w: w (s + s^2)
// The constraints in force are in the problem (docs/mpc.md#constraints): the loop's
// (LoopSettings::constraints), in each sub-episode its own (SubEpisode::constraints,
// phase_constraints.hpp); limits on outputs are named in the statistics, not planned.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "estimated_model.hpp"
#include "gainsched/config.hpp"
#include "gainsched/controller.hpp"
#include "gainsched/error.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/integrator_choice.hpp"
#include "gainsched/loop_settings.hpp"
#include "gainsched/optimal_control/shooting_solver.hpp"
#include "gainsched/optimal_control/steady_state_target.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plant_derivatives.hpp"
#include "gainsched/plugin.hpp"
#include "gainsched/scenario.hpp"
#include "phase_constraints.hpp"
#include "real_time_mode.hpp"

namespace gs::plugins {
namespace {

enum class TerminalCost { none, lqr, weight };

struct NmpcOptions {
  ShootingSettings shooting;
  bool preview = false;
  bool real_time = false;
  RealTimeModeSettings real_time_settings;
  std::vector<double> disturbances;
  std::vector<double> parameters;
  /// Which model it plans with, for the statistics: "nominal" (plant.parameters) or the
  /// parameters its settings override ("parameters: UA, k0").
  std::string model = "nominal";
  IntegratorChoice integrator;
  TerminalCost terminal_cost = TerminalCost::none;
  double terminal_cost_weight = 0.0;  ///< c of TerminalCost::weight
  std::vector<double> target_input_weight;
  bool nearest_branch = false;  ///< target_branch: nearest (else best)
  std::vector<std::pair<std::size_t, double>> held_inputs;
};

// `terminal_cost: none | lqr | <number >= 0>`.
void read_terminal_cost(const ConfigNode& s, NmpcOptions& o) {
  const auto node = s.find("terminal_cost");
  if (!node)
    return;
  if (node->is_scalar()) {
    const std::string text = node->as_string();
    if (text == "none")
      return;
    if (text == "lqr") {
      o.terminal_cost = TerminalCost::lqr;
      return;
    }
    double weight = -1.0;
    try {
      weight = node->as_double();
    } catch (const ConfigError&) {
    }
    if (weight >= 0.0 && std::isfinite(weight)) {
      o.terminal_cost = TerminalCost::weight;
      o.terminal_cost_weight = weight;
      return;
    }
  }
  node->fail_expected("none, lqr or a weight >= 0");
}

// `key: {name: value, ...}` over `values`; an unknown name fails at its own node.
template <class IndexOf>
void override_named(const ConfigNode& settings, std::string_view key, std::vector<double>& values,
                    IndexOf index_of) {
  const auto node = settings.find(key);
  if (!node)
    return;
  for (const auto& [name, value] : node->entries()) {
    std::size_t index = 0;
    try {
      index = index_of(name);
    } catch (const ConfigError& e) {
      value.fail(e.what());
    }
    // Outside the try: its ConfigError is located at the node already.
    values[index] = value.as_double();
  }
}

// The model's own disturbances and parameters are checked as plant.parameters are (the same
// nonfinite_rate): dx/dt finite at the initial state under the initial inputs. Otherwise every
// solve would fail and the input never move. The refusal is at the override that alone makes it
// so, if one does, else at the first of `disturbances` and `parameters` given.
void check_model(const ConfigNode& s, const Plant& plant, const LoopSettings& loop,
                 const NmpcOptions& o) {
  const std::vector<double> x =
      loop.initial_state.empty() ? plant.default_initial_state() : loop.initial_state;
  const std::vector<double> u =
      loop.initial_inputs.empty() ? plant.nominal_inputs() : loop.initial_inputs;
  std::vector<double> rates(plant.state_count(), 0.0);
  const auto nonfinite = [&](const std::vector<double>& d, const std::vector<double>& p) {
    return nonfinite_rate(plant, x, PlantInputs{u, d, p}, rates);
  };
  const std::string reason = nonfinite(o.disturbances, o.parameters);
  if (reason.empty())
    return;
  const std::string message = fmt::format(
      "{} at the initial state under the initial inputs with the model's disturbances and "
      "parameters: nmpc could not predict from there (check settings.parameters and "
      "settings.disturbances)",
      reason);
  const std::vector<double> base_parameters =
      loop.parameters.empty() ? plant.default_parameters() : loop.parameters;
  const std::vector<double> base_disturbances = plant.nominal_disturbances();
  for (const std::string_view key : {"parameters", "disturbances"}) {
    const auto node = s.find(key);
    if (!node)
      continue;
    for (const auto& [name, value] : node->entries()) {
      std::vector<double> d = base_disturbances;
      std::vector<double> p = base_parameters;
      if (key == "parameters")
        p[plant.parameter_index(name)] = value.as_double();
      else
        d[plant.disturbance_index(name)] = value.as_double();
      if (!nonfinite(d, p).empty())
        value.fail(message);
    }
  }
  for (const std::string_view key : {"parameters", "disturbances"}) {
    if (const auto node = s.find(key))
      node->fail(message);
  }
  s.fail(message);
}

// `mode` and what only one of the modes reads.
void read_mode(const ConfigNode& s, NmpcOptions& o) {
  const std::string mode = s.get_string("mode", "converged");
  if (mode == "real_time" || mode == "rti") {
    o.real_time = true;
  } else if (mode != "converged") {
    s["mode"].fail(fmt::format("expected converged, real_time or rti, got '{}'", mode));
  }
  if (!o.real_time) {
    for (const std::string_view key :
         {"initial_iterations", "extra_iterations", "step_threshold"}) {
      if (s.has(key))
        s[key].fail("a setting of mode: real_time (the converged mode iterates with Ipopt)");
    }
    return;
  }
  RealTimeModeSettings& rt = o.real_time_settings;
  rt.initial_iterations = s.get_size("initial_iterations", rt.initial_iterations);
  if (rt.initial_iterations == 0 || rt.initial_iterations > 1000) {
    s["initial_iterations"].fail(
        fmt::format("expected 1 to 1000 iterations, got {}", rt.initial_iterations));
  }
  rt.extra_iterations = s.get_size("extra_iterations", rt.extra_iterations);
  if (rt.extra_iterations > 1000) {
    s["extra_iterations"].fail(
        fmt::format("expected 0 to 1000 iterations, got {}", rt.extra_iterations));
  }
  rt.step_threshold = s.get_double("step_threshold", rt.step_threshold);
  if (!(rt.step_threshold > 0.0) || !std::isfinite(rt.step_threshold)) {
    s["step_threshold"].fail(
        fmt::format("expected a fraction of the input range > 0, got {}", rt.step_threshold));
  }
  for (const std::string_view key : {"hessian", "max_iterations", "max_solve_time"}) {
    if (s.has(key)) {
      s[key].fail(
          "mode: real_time takes one Gauss-Newton step per interval without Ipopt; this "
          "setting is Ipopt's (mode: converged)");
    }
  }
  if (s.has("control_horizon") && o.shooting.control_horizon != o.shooting.horizon) {
    s["control_horizon"].fail(
        "mode: real_time needs the control horizon equal to the horizon (its stage-wise QP has a "
        "free move per interval)");
  }
  if (o.shooting.state_bounds) {
    s["state_bounds"].fail(
        "mode: real_time bounds the inputs only (its stage-wise QP has no state bounds yet)");
  }
  if (o.shooting.hard_constraints == HardConstraints::exact) {
    s["hard_constraints"].fail(
        "mode: real_time holds state limits with the exact L1 penalty only (its stage-wise QP "
        "bounds the inputs); use hard_constraints: penalty or mode: converged");
  }
}

NmpcOptions read_options(const ControllerArgs& args) {
  const ConfigNode& s = args.settings;
  s.allow_only({"horizon",
                "control_horizon",
                "preview",
                "terminal_weight",
                "state_bounds",
                "max_iterations",
                "tolerance",
                "max_solve_time",
                "hessian",
                "integrator",
                "disturbances",
                "parameters",
                "mode",
                "initial_iterations",
                "extra_iterations",
                "step_threshold",
                "hard_constraints",
                "constraint_penalty",
                "soft_constraint_penalty",
                "terminal_cost",
                "target_input_weight",
                "target_branch",
                "held_inputs"});
  if (args.loop_settings == nullptr || args.integrator == nullptr)
    throw ConfigError("nmpc needs the loop's settings and integrator (made outside an experiment)");
  const LoopSettings& loop = *args.loop_settings;
  const Plant& plant = args.plant;
  try {
    refuse_without_derivatives(plant);
  } catch (const ConfigError& e) {
    s.fail(fmt::format("nmpc cannot predict this plant: {}", e.what()));
  }
  if (std::any_of(loop.input_delay.begin(), loop.input_delay.end(),
                  [](std::size_t d) { return d > 0; })) {
    s.fail("nmpc does not model loop.input_delay: its predictions would ignore the dead time");
  }
  NmpcOptions o;
  ShootingSettings& sh = o.shooting;
  sh.horizon = s.get_size("horizon", 20);
  if (sh.horizon == 0 || sh.horizon > 10000)
    s["horizon"].fail(fmt::format("expected 1 to 10000 control intervals, got {}", sh.horizon));
  sh.control_horizon = s.get_size("control_horizon", sh.horizon);
  if (sh.control_horizon == 0 || sh.control_horizon > sh.horizon) {
    s["control_horizon"].fail(
        fmt::format("expected 1 to the horizon ({}), got {}", sh.horizon, sh.control_horizon));
  }
  o.preview = s.get_bool("preview", false);
  sh.terminal_weight = s.get_double("terminal_weight", 1.0);
  if (!(sh.terminal_weight >= 0.0) || !std::isfinite(sh.terminal_weight))
    s["terminal_weight"].fail(fmt::format("expected a number >= 0, got {}", sh.terminal_weight));
  sh.state_bounds = s.get_bool("state_bounds", false);
  sh.max_iterations = s.get_size("max_iterations", 100);
  if (sh.max_iterations == 0 || sh.max_iterations > 100000) {
    s["max_iterations"].fail(
        fmt::format("expected 1 to 100000 iterations, got {}", sh.max_iterations));
  }
  sh.tolerance = s.get_double("tolerance", 1e-8);
  if (!(sh.tolerance > 0.0) || !(sh.tolerance < 1.0))
    s["tolerance"].fail(fmt::format("expected a number in (0, 1), got {}", sh.tolerance));
  sh.max_solve_seconds = s.get_double("max_solve_time", 0.0);
  if (!(sh.max_solve_seconds >= 0.0) || !std::isfinite(sh.max_solve_seconds))
    s["max_solve_time"].fail(fmt::format("expected seconds >= 0, got {}", sh.max_solve_seconds));
  // Gauss-Newton first by default (issue 29): the exact Hessian only where it does not converge.
  const auto hessian = s.find("hessian");
  sh.hessian = hessian ? parse_hessian_approximation(*hessian) : HessianApproximation::automatic;
  const ModelIntegratorSettings model_integrator =
      s.has("integrator") ? parse_model_integrator_settings(s["integrator"], *args.integrator)
                          : ModelIntegratorSettings{true, *args.integrator};
  sh.dt = args.loop.dt;
  sh.controlled_states = args.loop.controlled_states;
  sh.setpoint_error = loop.cost.setpoint_error;
  sh.input_change = loop.cost.input_change;
  sh.constraints = loop.constraints;
  if (const auto hard = s.find("hard_constraints"))
    sh.hard_constraints = parse_hard_constraints(*hard);
  for (const auto& [key, weight] :
       {std::pair{"constraint_penalty", &sh.constraint_penalty},
        std::pair{"soft_constraint_penalty", &sh.soft_constraint_penalty}}) {
    *weight = s.get_double(key, *weight);
    if (!(*weight > 0.0) || !std::isfinite(*weight))
      s[key].fail(fmt::format("expected a number > 0, got {}", *weight));
  }

  o.disturbances = plant.nominal_disturbances();
  override_named(s, "disturbances", o.disturbances,
                 [&](const std::string& name) { return plant.disturbance_index(name); });
  o.parameters = loop.parameters.empty() ? plant.default_parameters() : loop.parameters;
  override_named(s, "parameters", o.parameters,
                 [&](const std::string& name) { return plant.parameter_index(name); });
  if (auto overridden = s.find("parameters"); overridden && !overridden->keys().empty())
    o.model = fmt::format("parameters: {}", fmt::join(overridden->keys(), ", "));
  check_model(s, plant, loop, o);
  {
    // Chosen once, at the operating point every rollout starts from: the same on every thread.
    const std::vector<double> x =
        loop.initial_state.empty() ? plant.default_initial_state() : loop.initial_state;
    const std::vector<double> u =
        loop.initial_inputs.empty() ? plant.nominal_inputs() : loop.initial_inputs;
    o.integrator = choose_model_integrator(plant, x, PlantInputs{u, o.disturbances, o.parameters},
                                           sh.dt, *args.integrator, model_integrator);
    sh.integrator = o.integrator.settings;
  }
  read_terminal_cost(s, o);
  sh.target_terms = o.terminal_cost != TerminalCost::none;
  o.target_input_weight = loop.cost.input_change;
  override_named(s, "target_input_weight", o.target_input_weight,
                 [&](const std::string& name) { return plant.input_index(name); });
  for (const auto& [name, value] : s.find("target_input_weight")
                                       ? s["target_input_weight"].entries()
                                       : std::vector<std::pair<std::string, ConfigNode>>{}) {
    const double w = o.target_input_weight[plant.input_index(name)];
    if (!(w >= 0.0) || !std::isfinite(w))
      value.fail(fmt::format("expected a weight >= 0, got {}", w));
  }
  if (const auto branch = s.find("target_branch")) {
    const std::string text = branch->as_string();
    if (text != "best" && text != "nearest")
      branch->fail_expected("best or nearest");
    o.nearest_branch = text == "nearest";
  }
  if (const auto held = s.find("held_inputs")) {
    for (const auto& [name, value] : held->entries()) {
      std::size_t index = 0;
      try {
        index = plant.input_index(name);
      } catch (const ConfigError& e) {
        value.fail(e.what());
      }
      const double v = value.as_double();
      const InputInfo& info = plant.inputs()[index];
      if (!(v >= info.lower && v <= info.upper)) {
        value.fail(fmt::format("expected a value within the input's bounds [{}, {}], got {}",
                               info.lower, info.upper, v));
      }
      o.held_inputs.emplace_back(index, v);
    }
  }
  read_mode(s, o);
  // The real-time iteration's stage-wise QP has no terms of the target yet.
  if (o.real_time && s.has("terminal_cost") && o.terminal_cost != TerminalCost::none)
    s["terminal_cost"].fail("not a setting of mode: real_time yet (mode: converged has it)");
  return o;
}

class NmpcController final : public Controller {
 public:
  explicit NmpcController(const ControllerArgs& args)
      : plant_(args.plant),
        options_(read_options(args)),
        estimated_(plant_, options_.shooting.controlled_states, options_.disturbances,
                   options_.parameters) {
    make_solver();
  }
  NmpcController(const NmpcController& other)
      : Controller(other),
        plant_(other.plant_),
        options_(other.options_),
        estimated_(plant_, options_.shooting.controlled_states, options_.disturbances,
                   options_.parameters) {
    make_solver();
  }

  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<NmpcController>(*this);
  }
  void reset() override {
    has_plan_ = false;
    if (real_time_)
      real_time_->reset();
    has_target_ = false;
    starting_ = true;
  }

  void compute(const Observation& observation, std::span<double> inputs) override {
    if (starting_) {
      // The first step of a sub-episode: the limits in force during it.
      starting_ = false;
      use_limits(observation.sub_episode());
    }
    // With an estimate: its state, disturbances, parameters and output biases (offset-free).
    const bool estimated = observation.has_estimate();
    if (estimated)
      estimated_.read(observation);
    const auto x = estimated ? estimated_.state() : observation.measurement();
    if (real_time_) {
      if (estimated)
        real_time_->use_model(estimated_.disturbances(), estimated_.parameters());
      real_time_->compute(observation, x, inputs, [&](std::span<double> rows, std::size_t ahead) {
        write_setpoints(observation, rows, ahead);
        if (estimated)
          estimated_.bias_setpoints(rows);
      });
      return;
    }
    ShootingSolver& solver = *solver_;
    std::copy(x.begin(), x.end(), solver.initial_state().begin());
    const auto before = observation.previous_inputs();
    std::copy(before.begin(), before.end(), solver.previous_inputs().begin());
    solver.start_time() = observation.time();
    write_setpoints(observation, solver.setpoints(), 0);
    if (estimated)
      use_estimated_model(solver);
    if (options_.terminal_cost != TerminalCost::none)
      update_target(observation);
    if (has_plan_) {
      solver.guess_shifted(1);
    } else {
      solver.guess_constant();
    }
    const auto started = std::chrono::steady_clock::now();
    const SolveOutcome outcome = solver.solve();
    solve_seconds_.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    ++status_counts_[static_cast<std::size_t>(outcome.status)];
    iterations_ += outcome.iterations;
    if (outcome.exact_fallback)
      ++exact_fallbacks_;
    if (outcome.status == SolveStatus::solved) {
      has_plan_ = true;
      if (solver.active_slacks() > 0)
        ++slack_steps_;
    }
    // Solved: the new plan's first move. Otherwise the guess, which is the previous plan shifted
    // to this step (or u_{k-1} everywhere before any plan).
    const auto first = solver.inputs().first(inputs.size());
    std::copy(first.begin(), first.end(), inputs.begin());
    signals_[0] = static_cast<double>(outcome.status);
    signals_[1] = static_cast<double>(outcome.iterations);
  }

  std::vector<std::string> signal_names() const override {
    return {"nmpc_status", "nmpc_iterations"};
  }
  std::span<const double> signals() const override {
    return real_time_ ? real_time_->signals() : std::span<const double>(signals_);
  }

  ParameterSpace parameter_space() const override { return {}; }
  std::vector<double> parameters() const override { return {}; }
  void set_parameters(std::span<const double> values) override {
    if (!values.empty())
      throw ConfigError(fmt::format("nmpc has no tunable parameters, got {}", values.size()));
  }

  // Counts, and the solve times as a sample (gainsched/engine/loop/controller_statistics.hpp): the
  // summaries merge them over rollouts and threads and show the sample's median, 95th percentile
  // and max.
  nlohmann::json statistics() const override {
    nlohmann::json counts = real_time_ ? real_time_->statistics() : converged_statistics();
    counts["model"] = options_.model;
    // Both modes integrate the model with it (real time: its sensitivities too).
    counts["model_integrator"] = std::string(method_name(options_.integrator.settings.method));
    if (!unplanned_.empty())
      counts["unplanned_constraints"] = fmt::format("{}", fmt::join(unplanned_, ", "));
    // Only with an estimator: every other experiment's summary stays as it was.
    if (estimated_.resolved())
      counts["from_estimate"] = estimated_.description();
    return counts;
  }

 private:
  nlohmann::json converged_statistics() const {
    std::vector<double> milliseconds(solve_seconds_.size());
    std::transform(solve_seconds_.begin(), solve_seconds_.end(), milliseconds.begin(),
                   [](double seconds) { return 1e3 * seconds; });
    const std::size_t failures = solve_seconds_.size() - status_counts_[0];
    nlohmann::json counts = {
        {"solves", solve_seconds_.size()},      {"failures", failures},
        {"iteration_limit", status_counts_[1]}, {"time_limit", status_counts_[2]},
        {"solver_failed", status_counts_[3]},   {"iterations", iterations_},
        {"solve_time_ms", milliseconds}};
    // Only `hessian: auto` falls back; the other settings' statistics stay as they were.
    if (options_.shooting.hessian == HessianApproximation::automatic)
      counts["exact_fallbacks"] = exact_fallbacks_;
    // Only with declared constraints: every other experiment's summary stays as it was.
    if (!options_.shooting.constraints.empty() || solvers_->any_limits())
      counts["slack_active_steps"] = slack_steps_;
    if (options_.terminal_cost != TerminalCost::none) {
      counts["targets"] = targets_;
      counts["target_unreachable"] = targets_unreachable_;
      counts["target_distance"] = target_distances_;
      counts["target_branches"] = target_branches_;
      if (options_.terminal_cost == TerminalCost::lqr)
        counts["terminal_weight_fallback"] = lqr_fallbacks_;
    }
    return counts;
  }

  // A solver of the settings' problem within `limits` (a sub-episode's, plannable_constraints).
  std::unique_ptr<ShootingSolver> make_shooting(const std::vector<Constraint>& limits) const {
    ShootingSettings settings = options_.shooting;
    settings.constraints = limits;
    auto solver = std::make_unique<ShootingSolver>(plant_, std::move(settings));
    std::copy(options_.parameters.begin(), options_.parameters.end(), solver->parameters().begin());
    const std::size_t nd = plant_.disturbance_count();
    for (std::size_t j = 0; j < solver->horizon(); ++j) {
      std::copy(options_.disturbances.begin(), options_.disturbances.end(),
                solver->disturbances().begin() + static_cast<std::ptrdiff_t>(j * nd));
    }
    const std::size_t m = plant_.input_count();
    for (std::size_t j = 0; j < solver->control_horizon(); ++j) {
      for (const auto& [i, value] : options_.held_inputs) {
        solver->input_lower()[j * m + i] = value;
        solver->input_upper()[j * m + i] = value;
      }
    }
    if (options_.terminal_cost != TerminalCost::none) {
      std::copy(options_.target_input_weight.begin(), options_.target_input_weight.end(),
                solver->target_input_weight().begin());
    }
    return solver;
  }

  // The estimate's model in `solver`: its disturbances over the whole horizon, its parameters,
  // the setpoints less the output biases. A changed model makes the target stale.
  void use_estimated_model(ShootingSolver& solver) {
    estimated_.bias_setpoints(solver.setpoints());
    const auto d = estimated_.disturbances();
    const auto p = estimated_.parameters();
    const std::span<double> model_p = solver.parameters();
    const std::span<double> model_d = solver.disturbances();
    if (!std::equal(p.begin(), p.end(), model_p.begin()) ||
        !std::equal(d.begin(), d.end(), model_d.begin()))
      target_model_changed_ = true;
    std::copy(p.begin(), p.end(), model_p.begin());
    for (std::size_t j = 0; j < solver.horizon(); ++j)
      std::copy(d.begin(), d.end(), model_d.begin() + static_cast<std::ptrdiff_t>(j * d.size()));
  }

  // The solver of the limits in force: the sub-episode's (the loop's without one).
  void use_limits(const SubEpisode* sub) {
    if (sub == nullptr)
      return;
    note_unplanned(sub->constraints, unplanned_);
    if (real_time_) {
      real_time_->use_limits(sub->constraints);
      return;
    }
    solver_ = &solvers_->for_limits(
        sub->constraints,
        [this](const std::vector<Constraint>& limits) { return make_shooting(limits); });
  }

  void make_solver() {
    note_unplanned(options_.shooting.constraints, unplanned_);
    if (options_.real_time) {
      real_time_ = std::make_unique<RealTimeMode>(plant_, options_.shooting, options_.disturbances,
                                                  options_.parameters, options_.real_time_settings,
                                                  options_.held_inputs);
      return;
    }
    solvers_.emplace(
        plannable_constraints(options_.shooting.constraints),
        [this](const std::vector<Constraint>& limits) { return make_shooting(limits); });
    solver_ = &solvers_->loop_solver();
    // Room for a long episode's timings up front; a longer one grows the vector.
    solve_seconds_.reserve(4096);
    if (options_.terminal_cost == TerminalCost::none)
      return;
    const ShootingSettings& sh = options_.shooting;
    target_solver_ =
        std::make_unique<SteadyStateTargetSolver>(plant_, sh.controlled_states, sh.setpoint_error);
    target_setpoint_.assign(sh.controlled_states.size(), 0.0);
    lqr_input_weight_ = options_.target_input_weight;
    // The LQR needs R > 0: an input without weight gets a small one.
    const double largest =
        std::max(1.0, *std::max_element(sh.setpoint_error.begin(), sh.setpoint_error.end()));
    for (double& r : lqr_input_weight_)
      r = std::max(r, 1e-9 * largest);
  }

  // The steady state of the setpoint the horizon ends at (r_k, or with preview r_{k+N}), solved
  // again only when that setpoint changes: from the last target (the branch the plant is on), or
  // at a sub-episode's start from the measured state and the inputs applied.
  void update_target(const Observation& observation) {
    const std::size_t tracked = target_setpoint_.size();
    const auto last_row = solver_->setpoints().subspan((solver_->horizon() - 1) * tracked, tracked);
    if (has_target_ && !target_model_changed_ &&
        std::equal(last_row.begin(), last_row.end(), target_setpoint_.begin()))
      return;
    target_model_changed_ = false;
    std::copy(last_row.begin(), last_row.end(), target_setpoint_.begin());
    const std::size_t m = plant_.input_count();
    std::vector<double> lower(m), upper(m);
    for (std::size_t i = 0; i < m; ++i) {
      lower[i] = plant_.inputs()[i].lower;
      upper[i] = plant_.inputs()[i].upper;
    }
    for (const auto& [i, value] : options_.held_inputs)
      lower[i] = upper[i] = value;
    const std::span<const double> d(solver_->disturbances().data(), plant_.disturbance_count());
    // The model's parameters and the state planned from: the options' and the measurement, or
    // an estimate's.
    const std::span<const double> model_p = solver_->parameters();
    const std::span<const double> x0 =
        has_target_ ? std::span<const double>(target_.state) : solver_->initial_state();
    const std::span<const double> u0 =
        has_target_ ? std::span<const double>(target_.inputs) : observation.previous_inputs();
    std::vector<SteadyStateTarget> found =
        options_.nearest_branch
            ? std::vector<SteadyStateTarget>{}
            : target_solver_->candidates(x0, u0, target_setpoint_, lower, upper, d, model_p);
    if (found.empty())
      found.push_back(target_solver_->solve(x0, u0, target_setpoint_, lower, upper, d, model_p));
    target_branches_.push_back(static_cast<double>(found.size()));
    const SteadyStateTarget& target = found[choose_branch(found)];
    if (!set_target(target))
      ++lqr_fallbacks_;
    target_ = target;
    has_target_ = true;
    ++targets_;
    if (!target.reachable)
      ++targets_unreachable_;
    target_distances_.push_back(target.distance);
  }

  // Of several steady states of the setpoint, the one whose horizon problem from the current
  // state has the lowest objective (each solved from the guess the step would use); the plan is
  // restored, so the step's own solve starts from the same guess whichever is chosen. A branch
  // whose solve fails is not chosen unless every one fails (then the first, the nearest).
  std::size_t choose_branch(const std::vector<SteadyStateTarget>& found) {
    if (found.size() == 1)
      return 0;
    ShootingSolver& solver = *solver_;
    const std::vector<double> inputs(solver.inputs().begin(), solver.inputs().end());
    const std::vector<double> states(solver.states().begin(), solver.states().end());
    std::size_t chosen = 0;
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t b = 0; b < found.size(); ++b) {
      set_target(found[b]);
      std::ranges::copy(inputs, solver.inputs().begin());
      std::ranges::copy(states, solver.states().begin());
      if (has_plan_)
        solver.guess_shifted(1);
      else
        solver.guess_constant();
      const SolveOutcome outcome = solver.solve();
      iterations_ += outcome.iterations;
      if (outcome.status == SolveStatus::solved && outcome.objective < lowest) {
        lowest = outcome.objective;
        chosen = b;
      }
    }
    std::ranges::copy(inputs, solver.inputs().begin());
    std::ranges::copy(states, solver.states().begin());
    return chosen;
  }

  // The target's terms in the solver's problem: x_s, u_s and the terminal weight P. False when
  // the LQR's Riccati iteration did not converge (P = Q then).
  bool set_target(const SteadyStateTarget& target) {
    const std::span<const double> d(solver_->disturbances().data(), plant_.disturbance_count());
    std::copy(target.state.begin(), target.state.end(), solver_->target_state().begin());
    std::copy(target.inputs.begin(), target.inputs.end(), solver_->target_inputs().begin());
    const ShootingSettings& sh = options_.shooting;
    const std::span<double> p = solver_->terminal_matrix();
    const std::size_t n = plant_.state_count();
    bool solved = false;
    if (options_.terminal_cost == TerminalCost::lqr) {
      solved = lqr_terminal_weight(plant_, target.state, target.inputs, d, solver_->parameters(),
                                   sh.dt, sh.controlled_states, sh.setpoint_error,
                                   lqr_input_weight_, p);
    }
    if (!solved) {
      // P = c Q, Q the tracked states' weights; for a failed LQR, c = 1.
      const double c =
          options_.terminal_cost == TerminalCost::weight ? options_.terminal_cost_weight : 1.0;
      std::fill(p.begin(), p.end(), 0.0);
      for (std::size_t k = 0; k < sh.controlled_states.size(); ++k) {
        const std::size_t s_index = sh.controlled_states[k];
        p[s_index * n + s_index] += c * sh.setpoint_error[k];
      }
    }
    return solved || options_.terminal_cost != TerminalCost::lqr;
  }

  // Row j is the setpoint of x_{k+ahead+j+1}: r_k held, or with preview the sub-episode's own
  // (its last value past its end).
  void write_setpoints(const Observation& observation, std::span<double> rows,
                       std::size_t ahead) const {
    const auto r = observation.setpoint();
    const SubEpisode* sub = options_.preview ? observation.sub_episode() : nullptr;
    for (std::size_t j = 0; j < options_.shooting.horizon; ++j) {
      for (std::size_t k = 0; k < r.size(); ++k) {
        if (sub == nullptr) {
          rows[j * r.size() + k] = r[k];
        } else {
          const std::size_t step = std::min(observation.step() + ahead + j + 1, sub->steps - 1);
          rows[j * r.size() + k] = sub->setpoints[k].at(step);
        }
      }
    }
  }

  const Plant& plant_;
  NmpcOptions options_;
  // mode: converged, a solver per list of limits met (the loop's first) and the one in force.
  std::optional<PhaseSolvers<ShootingSolver>> solvers_;
  ShootingSolver* solver_ = nullptr;
  std::unique_ptr<RealTimeMode> real_time_;  // mode: real_time, instead of solvers_
  bool starting_ = true;                     ///< the next compute() is a sub-episode's first
  std::vector<std::string> unplanned_;       ///< note_unplanned: limits on outputs met
  bool has_plan_ = false;
  std::vector<double> solve_seconds_;
  std::size_t status_counts_[4] = {0, 0, 0, 0};
  std::size_t iterations_ = 0;
  std::size_t exact_fallbacks_ = 0;
  std::size_t slack_steps_ = 0;  ///< solved steps whose plan leaves a limit unmet (a slack > 0)
  double signals_[2] = {0.0, 0.0};
  // The steady-state target (terminal_cost other than none).
  std::unique_ptr<SteadyStateTargetSolver> target_solver_;
  std::vector<double> target_setpoint_, lqr_input_weight_, target_distances_, target_branches_;
  SteadyStateTarget target_;
  bool has_target_ = false;
  bool target_model_changed_ = false;  ///< an estimate changed d or p since the target was solved
  EstimatedModel estimated_;           ///< what an estimate replaces (estimated_model.hpp)
  std::size_t targets_ = 0, targets_unreachable_ = 0, lqr_fallbacks_ = 0;
};

}  // namespace
}  // namespace gs::plugins

GAINSCHED_EXPORT_CONTROLLER(gs::plugins::NmpcController, "nmpc", "1.0.0",
                            "nonlinear MPC: multiple shooting over the plant model, Ipopt or "
                            "real-time iteration")
