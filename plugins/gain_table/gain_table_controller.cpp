// Industrial gain scheduling: PID gains tabulated at a few breakpoints of a scheduling variable,
// interpolated linearly between them and held at the end values outside them.
//
// settings:
//   schedule_on: {setpoint: Cb} | {measurement: T}   (required) the scheduling variable: the
//       setpoint in force at the step (not the lagged one a policy is shown), or the latest
//       measurement of a plant state.
//   breakpoints: [0.1, 0.4, 0.8]       (required) strictly increasing; one breakpoint makes a
//       fixed-gain PID.
//   form, derivative_sign, tau_i_offset, parameterisation: as for the pid plugin.
//       parameterisation: physical (the tunable parameters are the table entries themselves,
//       within the loop's bounds) | normalised (each entry is a in [-1, 1] mapped linearly onto
//       the loop's bounds). Either way the YAML gives the table in physical units.
//   loops:
//     - measured: Cb
//       input: Tc
//       bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}   (required when normalised)
//       table: {kp: [...], tau_i: [...], tau_d: [...]}   (one value per breakpoint)
//
// Parameters: loop by loop, gain by gain (kp, tau_i, tau_d), breakpoint by breakpoint, named
// "Cb.kp[0]", "Cb.kp[1]", ... Signals: the interpolated gains used (kp_Cb, tau_i_Cb, ...).
#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/controller.hpp"
#include "gainsched/error.hpp"
#include "gainsched/pid_law.hpp"
#include "gainsched/pid_settings.hpp"
#include "gainsched/plant.hpp"
#include "gainsched/plugin.hpp"

namespace gs::plugins {
namespace {

class GainTableController final : public Controller {
 public:
  explicit GainTableController(const ControllerArgs& args) {
    const ConfigNode& s = args.settings;
    s.allow_only({"schedule_on", "breakpoints", "form", "parameterisation", "derivative_sign",
                  "tau_i_offset", "loops"});
    read_schedule(s["schedule_on"], args);
    const PidOptions options = read_options(s);

    const ConfigNode breakpoints = s["breakpoints"];
    breakpoints_ = breakpoints.as_doubles();
    if (breakpoints_.empty())
      breakpoints.fail("expected at least one breakpoint");
    for (std::size_t i = 1; i < breakpoints_.size(); ++i) {
      if (!(breakpoints_[i - 1] < breakpoints_[i])) {
        breakpoints.at(i).fail(fmt::format("breakpoints must increase strictly, found {} after {}",
                                           breakpoints_[i], breakpoints_[i - 1]));
      }
    }
    const std::size_t points = breakpoints_.size();

    const auto loops = read_pid_loops(
        s["loops"], args, options,
        normalised_ ? PidBoundsRule::normalised : PidBoundsRule::optional, {"table"});
    std::vector<PidLoop> pid_loops;
    std::vector<double> initial;
    for (const auto& loop : loops) {
      pid_loops.push_back(loop.loop);
      const ConfigNode table = loop.node["table"];
      table.allow_only({"kp", "tau_i", "tau_d"});
      for (std::size_t g = 0; g < kPidGainNames.size(); ++g) {
        const auto [low, high] = loop.bounds[g];
        const ConfigNode column = table[kPidGainNames[g]];
        const auto values = column.as_doubles();
        if (values.size() != points) {
          column.fail(fmt::format("expected {} values (one per breakpoint), found {}", points,
                                  values.size()));
        }
        for (std::size_t p = 0; p < points; ++p) {
          if (values[p] < low || values[p] > high) {
            column.at(p).fail(
                fmt::format("{} is outside its bounds [{}, {}]", values[p], low, high));
          }
          space_.names.push_back(fmt::format("{}.{}[{}]", loop.measured, kPidGainNames[g], p));
          space_.lower.push_back(normalised_ ? -1.0 : low);
          space_.upper.push_back(normalised_ ? 1.0 : high);
          gain_low_.push_back(low);
          gain_high_.push_back(high);
          initial.push_back(normalised_ ? to_unit_interval(values[p], low, high) : values[p]);
        }
        signal_names_.push_back(fmt::format("{}_{}", kPidGainNames[g], loop.measured));
      }
    }
    auto [lower, upper] = input_bounds(args.plant);
    layer_ = PidLayer(std::move(pid_loops), options, std::move(lower), std::move(upper));
    gains_.resize(layer_.loops().size());
    signals_.assign(signal_names_.size(), 0.0);
    table_.assign(space_.size(), 0.0);
    set_parameters(initial);
  }

  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<GainTableController>(*this);
  }
  std::size_t history_depth() const override { return 1; }
  std::optional<std::vector<std::size_t>> observed_states() const override {
    std::vector<std::size_t> states = layer_.observed_states();
    if (!schedule_on_setpoint_ &&
        std::find(states.begin(), states.end(), schedule_index_) == states.end()) {
      states.push_back(schedule_index_);
    }
    return states;
  }
  void reset() override { layer_.reset(); }

  void compute(const Observation& observation, std::span<double> inputs) override {
    const double x = schedule_on_setpoint_ ? observation.setpoint()[schedule_index_]
                                           : observation.measurement(0)[schedule_index_];
    // Segment [lo, lo + 1] and the weight of its upper end; outside the breakpoints the nearest
    // end's gains hold (weight 0 on a one-point segment).
    std::size_t lo = 0;
    double w = 0.0;
    const std::size_t points = breakpoints_.size();
    if (x >= breakpoints_.back()) {
      lo = points - 1;
    } else if (x > breakpoints_.front()) {
      lo = static_cast<std::size_t>(std::upper_bound(breakpoints_.begin(), breakpoints_.end(), x) -
                                    breakpoints_.begin()) -
           1;
      w = (x - breakpoints_[lo]) / (breakpoints_[lo + 1] - breakpoints_[lo]);
    }
    for (std::size_t g = 0; g < signals_.size(); ++g) {
      const double* column = table_.data() + g * points;
      signals_[g] = w == 0.0 ? column[lo] : (1.0 - w) * column[lo] + w * column[lo + 1];
    }
    for (std::size_t loop = 0; loop < gains_.size(); ++loop) {
      gains_[loop] = PidGains{signals_[3 * loop], signals_[3 * loop + 1], signals_[3 * loop + 2]};
    }
    layer_.compute(observation, gains_, inputs);
  }

  std::vector<std::string> signal_names() const override { return signal_names_; }
  std::span<const double> signals() const override { return signals_; }

  ParameterSpace parameter_space() const override { return space_; }
  std::vector<double> parameters() const override { return parameters_; }
  void set_parameters(std::span<const double> values) override {
    if (values.size() != space_.size()) {
      throw ConfigError(
          fmt::format("gain_table: expected {} parameters, got {}", space_.size(), values.size()));
    }
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) {
        throw ConfigError(
            fmt::format("gain_table: parameter {} ({}) is not finite", i, space_.names[i]));
      }
    }
    parameters_.assign(values.begin(), values.end());
    for (std::size_t i = 0; i < values.size(); ++i) {
      table_[i] =
          normalised_ ? from_unit_interval(values[i], gain_low_[i], gain_high_[i]) : values[i];
    }
  }

 private:
  void read_schedule(const ConfigNode& node, const ControllerArgs& args) {
    node.allow_only({"setpoint", "measurement"});
    const bool setpoint = node.has("setpoint");
    if (setpoint == node.has("measurement")) {
      node.fail_expected(
          "exactly one of {setpoint: <controlled variable>} or "
          "{measurement: <state>}");
    }
    schedule_on_setpoint_ = setpoint;
    if (setpoint) {
      const ConfigNode name = node["setpoint"];
      schedule_index_ = args.loop.controlled_index(name.as_string(), name);
    } else {
      const ConfigNode name = node["measurement"];
      try {
        schedule_index_ = args.plant.state_index(name.as_string());
      } catch (const ConfigError& e) {
        name.fail(e.what());
      }
    }
  }

  PidOptions read_options(const ConfigNode& s) {
    if (auto p = s.find("parameterisation")) {
      normalised_ = p->as_choice({"physical", "normalised"}) == "normalised";
    }
    return read_pid_options(s);
  }

  bool schedule_on_setpoint_ = true;
  std::size_t schedule_index_ = 0;  // setpoint index or plant state index
  bool normalised_ = false;
  std::vector<double> breakpoints_;
  PidLayer layer_;
  ParameterSpace space_;
  std::vector<double> gain_low_;  // per parameter
  std::vector<double> gain_high_;
  std::vector<double> parameters_;
  // The physical table, in parameter order: column (loop, gain) g holds breakpoints
  // [g * points, (g + 1) * points).
  std::vector<double> table_;
  std::vector<PidGains> gains_;
  std::vector<std::string> signal_names_;
  std::vector<double> signals_;  // the interpolated gains, loop by loop
};

}  // namespace
}  // namespace gs::plugins

GAINSCHED_EXPORT_CONTROLLER(gs::plugins::GainTableController, "gain_table", "1.0.0",
                            "PID gains scheduled on a setpoint or measurement by table lookup")
