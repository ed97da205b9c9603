#pragma once
// The plant conformance kit: one typed GoogleTest suite that any plant plugin can be run through.
//
// Describe the plant under test by a small struct, then instantiate the suite for it, at global
// scope, in a test linked against gainsched::plant_conformance (GoogleTest and its main):
//
//   #include "gainsched/testing/plant_conformance.hpp"
//
//   struct HeatedTank {
//     static std::string plugin() { return "heated_tank"; }  // a plugin name, or a path to a .so
//     static gs::conformance::Options options() {            // optional
//       return {.plugin_directories = {"/path/to/build"}};
//     }
//   };
//   GAINSCHED_PLANT_CONFORMANCE(HeatedTank, HeatedTank);
//
// gainsched_add_plant_conformance_test() (GainschedConformance.cmake) writes that file for you.
// Every check is also a free function returning ::testing::AssertionResult, for use in any test.
// docs/plugins.md lists the checks and their tolerances.
//
// The allocation check counts malloc, calloc and realloc only in an executable where exactly one
// source file defines GAINSCHED_PLANT_CONFORMANCE_COUNT_ALLOCATIONS before including this header
// (that file then defines those three functions, see the end of this header); elsewhere it skips.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <latch>
#include <limits>
#include <memory>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <vector>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"
#include "gainsched/integrator.hpp"
#include "gainsched/plant_derivatives.hpp"
#include "gainsched/plugin_loader.hpp"
#include "gainsched/random.hpp"
#include "gainsched/testing/sanitizer.hpp"
#include "gainsched/version.hpp"

namespace gs::conformance {

/// Where a plant is evaluated. An empty vector stands for the plant's defaults (default initial
/// state, nominal inputs and disturbances, default parameters).
struct OperatingPoint {
  std::string label{};
  std::vector<double> state{};
  std::vector<double> inputs{};
  std::vector<double> disturbances{};
  std::vector<double> parameters{};
};

/// How a plant is put through the suite; every field has a default.
struct Options {
  /// Searched first by the loader (PluginLoader::add_directory).
  std::vector<std::filesystem::path> plugin_directories{};
  /// The name the plugin is loaded by in the by-name check. Empty: plugin() itself when it is a
  /// name, else <name> of its file name gainsched-plant-<name>.so.
  std::string name{};
  /// The plant's `settings:` as YAML.
  std::string settings = "{}";
  /// Whether the plant must refuse a settings key it does not know (ConfigError).
  bool refuses_unknown_settings = true;
  /// Evaluated in addition to the defaults and the random points.
  std::vector<OperatingPoint> operating_points{};
  /// Points drawn inside the bounds (see sample_points()).
  std::size_t random_points = 8;
  std::uint64_t seed = 7;
  /// Jacobian against central differences: |J - D| <= rtol max(|J|, |D|) + atol R_i / s_k (see
  /// check_jacobian()).
  double jacobian_rtol = 1e-5;
  double jacobian_atol = 1e-8;
  /// The concurrent-episode check: `threads` episodes of `steps` control intervals of `dt` (in the
  /// plant's time unit), each with its own random input sequence, integrated by each method.
  std::size_t threads = 4;
  std::size_t steps = 20;
  double dt = 1.0;
  /// Each episode's inputs are nominal + input_excursion (upper - lower) U(-1, 1), clamped.
  double input_excursion = 0.1;
  std::vector<IntegrationMethod> methods{IntegrationMethod::cvode_bdf, IntegrationMethod::dp45};
};

namespace detail {

// The allocation counter (see the end of this header). Not thread_local: only the single-threaded
// allocation check counts, and TLS access inside malloc is best avoided.
inline bool counting_allocations = false;
inline std::size_t allocations = 0;
inline bool allocation_counter_installed = false;

inline bool is_path(std::string_view plugin) {
  return plugin.find('/') != std::string_view::npos ||
         (plugin.size() > 3 && plugin.substr(plugin.size() - 3) == ".so");
}

inline std::string name_from_file(std::string_view plugin) {
  std::string stem = std::filesystem::path(plugin).stem().string();
  constexpr std::string_view prefix = "gainsched-plant-";
  if (stem.rfind(prefix, 0) == 0)
    stem.erase(0, prefix.size());
  return stem;
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

inline std::string join(const std::vector<double>& values) {
  std::ostringstream out;
  out.precision(17);
  out << '[';
  for (std::size_t i = 0; i < values.size(); ++i)
    out << (i ? ", " : "") << values[i];
  out << ']';
  return out.str();
}

template <class Info>
std::vector<std::string> names_of(const std::vector<Info>& variables) {
  std::vector<std::string> names;
  for (const auto& v : variables)
    names.push_back(v.name);
  return names;
}

// Collects failures; converts to an AssertionResult that lists all of them.
class Report {
 public:
  std::ostream& fail() {
    ++count_;
    return out_ << "\n  ";
  }
  ::testing::AssertionResult result() const {
    if (count_ == 0)
      return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << count_ << " problem(s):" << out_.str();
  }

 private:
  std::size_t count_ = 0;
  std::ostringstream out_;
};

// The values of one point with the defaults filled in, and spans over them.
struct ResolvedPoint {
  std::string label;
  std::vector<double> x, u, d, p;
  PlantInputs held() const { return {u, d, p}; }
};

inline ResolvedPoint resolve(const Plant& plant, const OperatingPoint& point) {
  ResolvedPoint r{point.label, point.state, point.inputs, point.disturbances, point.parameters};
  if (r.x.empty())
    r.x = plant.default_initial_state();
  if (r.u.empty())
    r.u = plant.nominal_inputs();
  if (r.d.empty())
    r.d = plant.nominal_disturbances();
  if (r.p.empty())
    r.p = plant.default_parameters();
  const auto check = [&](const std::vector<double>& v, std::size_t n, const char* what) {
    if (v.size() != n) {
      std::ostringstream m;
      m << "operating point '" << point.label << "' has " << v.size() << " " << what
        << " values, the plant has " << n;
      throw Error(m.str());
    }
  };
  check(r.x, plant.state_count(), "state");
  check(r.u, plant.input_count(), "input");
  check(r.d, plant.disturbance_count(), "disturbance");
  check(r.p, plant.parameter_count(), "parameter");
  return r;
}

// What happens to a state in the random points: its bounds where finite, else the default
// initial value -+ max(|initial|, 1).
inline void sampling_range(const StateInfo& s, double& low, double& high) {
  const double reach = std::max(std::abs(s.initial), 1.0);
  low = std::isfinite(s.lower) ? s.lower : s.initial - reach;
  high = std::isfinite(s.upper) ? s.upper : s.initial + reach;
}

constexpr double kGuard = -1234.5678;  // written around output spans to catch stray writes

}  // namespace detail

/// The defaults, then `random_points` points drawn from Random(seed): each state uniform in its
/// [lower, upper] where finite (else in initial -+ max(|initial|, 1)), each input uniform in its
/// [lower, upper], disturbances nominal and parameters default; then `operating_points`.
inline std::vector<OperatingPoint> sample_points(const Plant& plant, const Options& options) {
  std::vector<OperatingPoint> points{{.label = "defaults"}};
  Random random(options.seed);
  for (std::size_t k = 0; k < options.random_points; ++k) {
    OperatingPoint point{.label = "random point " + std::to_string(k + 1)};
    for (const auto& s : plant.states()) {
      double low = 0.0, high = 0.0;
      detail::sampling_range(s, low, high);
      point.state.push_back(random.uniform(low, high));
    }
    for (const auto& u : plant.inputs())
      point.inputs.push_back(random.uniform(u.lower, u.upper));
    points.push_back(std::move(point));
  }
  points.insert(points.end(), options.operating_points.begin(), options.operating_points.end());
  return points;
}

/// Names: non-empty, free of white space, control characters and , " ' : # { } [ ] (they are
/// trajectory CSV columns and unquoted YAML keys); unique within parameters and across states,
/// inputs and disturbances (which share the trajectory's columns); none of the trajectory's own
/// columns sub_episode, step, time, cost.
inline ::testing::AssertionResult check_names(const Plant& plant) {
  detail::Report report;
  std::set<std::string> columns;
  std::set<std::string> parameters;
  const auto check = [&](const std::string& name, const char* kind, std::set<std::string>& seen) {
    if (name.empty()) {
      report.fail() << "a " << kind << " has an empty name";
      return;
    }
    for (const char c : name) {
      const auto byte = static_cast<unsigned char>(c);
      if (byte <= 0x20 || byte == 0x7f ||
          std::string_view(",\"':#{}[]").find(c) != std::string_view::npos) {
        report.fail() << kind << " '" << name << "': character '" << c
                      << "' is not allowed in a name (CSV column, YAML key)";
        break;
      }
    }
    for (const char* reserved : {"sub_episode", "step", "time", "cost"}) {
      if (name == reserved && &seen == &columns)
        report.fail() << kind << " '" << name << "' takes the name of a trajectory column";
    }
    if (!seen.insert(name).second) {
      report.fail() << kind << " '" << name << "': the name is used twice"
                    << (&seen == &columns ? " among states, inputs and disturbances" : "");
    }
  };
  for (const auto& s : plant.states())
    check(s.name, "state", columns);
  for (const auto& u : plant.inputs())
    check(u.name, "input", columns);
  for (const auto& d : plant.disturbances())
    check(d.name, "disturbance", columns);
  for (const auto& p : plant.parameters())
    check(p.name, "parameter", parameters);
  return report.result();
}

/// Every state, input, disturbance and parameter has a unit ("1" or "-" for dimensionless), and
/// time_unit() is one of kTimeUnits.
inline ::testing::AssertionResult check_units(const Plant& plant) {
  detail::Report report;
  if (!is_time_unit(plant.time_unit())) {
    auto& message = report.fail() << "time_unit() is '" << plant.time_unit() << "', not one of";
    for (std::string_view unit : kTimeUnits)
      message << " " << unit;
  }
  const auto check = [&](const auto& variables, const char* kind) {
    for (const auto& v : variables) {
      if (v.unit.empty())
        report.fail() << kind << " '" << v.name << "' has no unit (use \"1\" if dimensionless)";
    }
  };
  check(plant.states(), "state");
  check(plant.inputs(), "input");
  check(plant.disturbances(), "disturbance");
  check(plant.parameters(), "parameter");
  return report.result();
}

/// States: lower < upper (either may be infinite), a finite initial value in [lower, upper].
/// Inputs: finite lower < upper, a nominal value in [lower, upper]. Disturbance nominals finite.
/// Parameters: lower <= upper (either may be infinite), a finite default in [lower, upper].
inline ::testing::AssertionResult check_bounds(const Plant& plant) {
  detail::Report report;
  for (const auto& s : plant.states()) {
    if (!(s.lower < s.upper))
      report.fail() << "state '" << s.name << "': lower " << s.lower << " is not below upper "
                    << s.upper;
    if (!std::isfinite(s.initial) || !(s.lower <= s.initial && s.initial <= s.upper))
      report.fail() << "state '" << s.name << "': initial " << s.initial << " is not a finite "
                    << "value in [" << s.lower << ", " << s.upper << "]";
  }
  for (const auto& u : plant.inputs()) {
    if (!std::isfinite(u.lower) || !std::isfinite(u.upper) || !(u.lower < u.upper))
      report.fail() << "input '" << u.name << "': bounds [" << u.lower << ", " << u.upper
                    << "] are not finite with lower < upper";
    if (!(u.lower <= u.nominal && u.nominal <= u.upper))
      report.fail() << "input '" << u.name << "': nominal " << u.nominal << " is not in ["
                    << u.lower << ", " << u.upper << "]";
  }
  for (const auto& d : plant.disturbances()) {
    if (!std::isfinite(d.nominal))
      report.fail() << "disturbance '" << d.name << "': nominal " << d.nominal << " is not finite";
  }
  for (const auto& p : plant.parameters()) {
    if (!(p.lower <= p.upper))
      report.fail() << "parameter '" << p.name << "': lower " << p.lower << " is above upper "
                    << p.upper;
    if (!std::isfinite(p.default_value) ||
        !(p.lower <= p.default_value && p.default_value <= p.upper))
      report.fail() << "parameter '" << p.name << "': default " << p.default_value
                    << " is not a finite value in [" << p.lower << ", " << p.upper << "]";
  }
  return report.result();
}

/// At least one state and one input; the default vectors have one entry per variable; each
/// *_index(name) finds the variable at its own position.
inline ::testing::AssertionResult check_sizes(const Plant& plant) {
  detail::Report report;
  if (plant.state_count() == 0)
    report.fail() << "the plant declares no state";
  if (plant.input_count() == 0)
    report.fail() << "the plant declares no input";
  const auto size = [&](std::size_t got, std::size_t want, const char* what) {
    if (got != want)
      report.fail() << what << " has " << got << " entries for " << want << " variables";
  };
  size(plant.default_initial_state().size(), plant.state_count(), "default_initial_state()");
  size(plant.nominal_inputs().size(), plant.input_count(), "nominal_inputs()");
  size(plant.nominal_disturbances().size(), plant.disturbance_count(), "nominal_disturbances()");
  size(plant.default_parameters().size(), plant.parameter_count(), "default_parameters()");
  const auto index = [&](const auto& variables, auto lookup, const char* kind) {
    for (std::size_t i = 0; i < variables.size(); ++i) {
      try {
        const std::size_t found = lookup(variables[i].name);
        if (found != i)
          report.fail() << kind << " '" << variables[i].name << "' is at " << i
                        << " but its index lookup gives " << found;
      } catch (const std::exception& e) {
        report.fail() << kind << " '" << variables[i].name << "': index lookup threw " << e.what();
      }
    }
  };
  index(
      plant.states(), [&](const std::string& n) { return plant.state_index(n); }, "state");
  index(
      plant.inputs(), [&](const std::string& n) { return plant.input_index(n); }, "input");
  index(
      plant.disturbances(), [&](const std::string& n) { return plant.disturbance_index(n); },
      "disturbance");
  index(
      plant.parameters(), [&](const std::string& n) { return plant.parameter_index(n); },
      "parameter");
  return report.result();
}

/// At each point, derivatives() returns without throwing, writes every entry of dxdt with a
/// finite value, writes nothing outside dxdt, and gives bitwise the same result when called again.
inline ::testing::AssertionResult check_derivatives(const Plant& plant,
                                                    const std::vector<OperatingPoint>& points) {
  detail::Report report;
  const std::size_t n = plant.state_count();
  for (const auto& point : points) {
    try {
      const auto r = detail::resolve(plant, point);
      std::vector<double> first(n + 2, std::numeric_limits<double>::quiet_NaN());
      std::vector<double> second(n + 2, std::numeric_limits<double>::quiet_NaN());
      first.front() = first.back() = second.front() = second.back() = detail::kGuard;
      plant.derivatives(0.0, r.x, r.held(), std::span<double>(first).subspan(1, n));
      plant.derivatives(0.0, r.x, r.held(), std::span<double>(second).subspan(1, n));
      if (first.front() != detail::kGuard || first.back() != detail::kGuard)
        report.fail() << point.label << ": derivatives() wrote outside dxdt";
      for (std::size_t i = 0; i < n; ++i) {
        const double value = first[i + 1];
        if (!std::isfinite(value))
          report.fail() << point.label << ": d" << plant.states()[i].name << "/dt = " << value
                        << " (unwritten if nan) at x = " << detail::join(r.x)
                        << ", u = " << detail::join(r.u);
        else if (!detail::same_bits(value, second[i + 1]))
          report.fail() << point.label << ": d" << plant.states()[i].name << "/dt is " << value
                        << ", then " << second[i + 1] << " on a second call";
      }
    } catch (const std::exception& e) {
      report.fail() << point.label << ": " << e.what();
    }
  }
  return report.result();
}

namespace detail {

/// check_jacobian() and check_input_jacobian(): `analytic(r, held, out)` writes the n x m matrix
/// whose columns differentiate f with respect to `variable`.
template <class Analytic>
::testing::AssertionResult check_against_differences(const Plant& plant,
                                                     const std::vector<OperatingPoint>& points,
                                                     double rtol, double atol,
                                                     DifferentiatedVariable variable,
                                                     const char* function, Analytic analytic) {
  Report report;
  const std::size_t n = plant.state_count();
  const bool by_state = variable == DifferentiatedVariable::states;
  const std::size_t m = by_state ? n : plant.input_count();
  for (const auto& point : points) {
    try {
      const auto r = resolve(plant, point);
      const PlantInputs held = r.held();
      std::vector<double> buffer(n * m + 2, std::numeric_limits<double>::quiet_NaN());
      buffer.front() = buffer.back() = kGuard;
      const std::span<double> exact_matrix = std::span<double>(buffer).subspan(1, n * m);
      analytic(r, held, exact_matrix);
      if (buffer.front() != kGuard || buffer.back() != kGuard)
        report.fail() << point.label << ": " << function << " wrote outside the " << n << " x " << m
                      << " matrix";
      std::vector<double> f(n), numeric(n * m), scale(m);
      std::vector<double> scratch(derivative_scratch_size(plant));
      plant.derivatives(0.0, r.x, held, f);
      difference_jacobian(plant, variable, 0.0, r.x, held, numeric, scratch);
      for (std::size_t k = 0; k < m; ++k) {
        const double reference = by_state ? plant.states()[k].initial : plant.inputs()[k].nominal;
        scale[k] = std::max(std::abs(by_state ? r.x[k] : r.u[k]), std::abs(reference));
        if (scale[k] == 0.0)
          scale[k] = 1.0;
      }
      for (std::size_t i = 0; i < n; ++i) {
        double row = std::abs(f[i]);
        for (std::size_t k = 0; k < m; ++k)
          row = std::max(row, std::abs(numeric[i + k * n]) * scale[k]);
        for (std::size_t k = 0; k < m; ++k) {
          const double exact = exact_matrix[i + k * n];
          const double approx = numeric[i + k * n];
          const std::string entry = "d(d" + plant.states()[i].name + "/dt)/d" +
                                    (by_state ? plant.states()[k].name : plant.inputs()[k].name);
          if (!std::isfinite(exact)) {
            report.fail() << point.label << ": " << entry << " = " << exact
                          << " (unwritten if nan)";
            continue;
          }
          const double tolerance =
              rtol * std::max(std::abs(exact), std::abs(approx)) + atol * row / scale[k];
          if (!(std::abs(exact - approx) <= tolerance)) {
            report.fail() << point.label << ": " << entry << " = " << exact << ", differences give "
                          << approx << " (|difference| " << std::abs(exact - approx)
                          << " > tolerance " << tolerance << ") at x = " << join(r.x)
                          << ", u = " << join(r.u);
          }
        }
      }
    } catch (const std::exception& e) {
      report.fail() << point.label << ": " << e.what();
    }
  }
  return report.result();
}

}  // namespace detail

/// At each point, jacobian() writes every one of the n x n entries (column-major) finitely and
/// nothing outside them, and matches differences of derivatives() (gs::difference_jacobian(),
/// plant_derivatives.hpp: for column k the step is h_k = cbrt(eps) s_k with
/// s_k = max(|x_k|, |initial_k|), 1 where both are 0, central where [x_k - h_k, x_k + h_k] lies
/// inside the state's bounds, else one-sided three-point inside them; both err by O(h^2)).
/// Entry (i, k) passes when
///   |J_ik - D_ik| <= rtol max(|J_ik|, |D_ik|) + atol R_i / s_k,  R_i = max(|f_i|, max_k |D_ik|
///   s_k),
/// R_i being the size of row i in f's own unit, so the floor needs no unit of its own.
inline ::testing::AssertionResult check_jacobian(const Plant& plant,
                                                 const std::vector<OperatingPoint>& points,
                                                 double rtol, double atol) {
  return detail::check_against_differences(
      plant, points, rtol, atol, DifferentiatedVariable::states, "jacobian()",
      [&](const auto& r, const PlantInputs& held, std::span<double> out) {
        plant.jacobian(0.0, r.x, held, out);
      });
}

/// As check_jacobian(), for input_jacobian() (n x input_count()) against differences in the
/// inputs (s_k = max(|u_k|, |nominal_k|), the step kept inside the input's bounds).
inline ::testing::AssertionResult check_input_jacobian(const Plant& plant,
                                                       const std::vector<OperatingPoint>& points,
                                                       double rtol, double atol) {
  return detail::check_against_differences(
      plant, points, rtol, atol, DifferentiatedVariable::inputs, "input_jacobian()",
      [&](const auto& r, const PlantInputs& held, std::span<double> out) {
        plant.input_jacobian(0.0, r.x, held, out);
      });
}

/// True when this executable counts allocations (GAINSCHED_PLANT_CONFORMANCE_COUNT_ALLOCATIONS
/// in one of its files) and the counter sees a malloc.
inline bool allocation_counter_works() {
  if (!detail::allocation_counter_installed)
    return false;
  // Through a volatile pointer, so the compiler cannot drop the pair.
  void* (*volatile allocate)(std::size_t) = std::malloc;
  detail::allocations = 0;
  detail::counting_allocations = true;
  void* block = allocate(16);
  detail::counting_allocations = false;
  std::free(block);
  return detail::allocations > 0;
}

/// derivatives() (and jacobian(), input_jacobian() when the plant has them) allocate nothing at any
/// point, counted after one warm-up call per point. Needs allocation_counter_works().
inline ::testing::AssertionResult check_no_allocation(const Plant& plant,
                                                      const std::vector<OperatingPoint>& points) {
  detail::Report report;
  const std::size_t n = plant.state_count();
  std::vector<double> dxdt(n), dfdx(n * n), dfdu(n * plant.input_count());
  for (const auto& point : points) {
    try {
      const auto r = detail::resolve(plant, point);
      const PlantInputs held = r.held();
      const auto count = [&](auto call) {
        call();  // warm-up: a function-local static may allocate once
        detail::allocations = 0;
        detail::counting_allocations = true;
        call();
        detail::counting_allocations = false;
        return detail::allocations;
      };
      if (const std::size_t c = count([&] { plant.derivatives(0.0, r.x, held, dxdt); }))
        report.fail() << point.label << ": derivatives() allocated " << c << " time(s)";
      if (plant.has_jacobian()) {
        if (const std::size_t c = count([&] { plant.jacobian(0.0, r.x, held, dfdx); }))
          report.fail() << point.label << ": jacobian() allocated " << c << " time(s)";
      }
      if (plant.has_input_jacobian()) {
        if (const std::size_t c = count([&] { plant.input_jacobian(0.0, r.x, held, dfdu); }))
          report.fail() << point.label << ": input_jacobian() allocated " << c << " time(s)";
      }
    } catch (const std::exception& e) {
      detail::counting_allocations = false;
      report.fail() << point.label << ": " << e.what();
    }
  }
  return report.result();
}

/// The same plugin loaded by name and by path: the descriptor says kind plant, `name`, a version
/// starting with a digit, a summary and this gainsched's ABI version; the file is
/// gainsched-plant-<name>.so; both plants declare the same variables as `reference`.
inline ::testing::AssertionResult check_loading(PluginLoader& loader, const std::string& name,
                                                const std::string& settings_yaml,
                                                const Plant& reference) {
  detail::Report report;
  try {
    const PluginInfo info = loader.find(PluginKind::plant, name);
    if (info.kind != PluginKind::plant)
      report.fail() << "descriptor kind is " << plugin_kind_name(info.kind) << ", not plant";
    if (info.name != name)
      report.fail() << "descriptor name '" << info.name << "' != " << name;
    if (info.version.empty() || !std::isdigit(static_cast<unsigned char>(info.version[0])))
      report.fail() << "descriptor version '" << info.version << "' is not a version number";
    if (info.summary.empty())
      report.fail() << "descriptor has an empty summary";
    if (info.abi_version != kAbiVersion)
      report.fail() << "descriptor ABI " << info.abi_version << " != " << kAbiVersion;
    if (info.file.filename() != "gainsched-plant-" + name + ".so")
      report.fail() << "found as " << info.file << ", not gainsched-plant-" << name << ".so";
    const ConfigNode settings = ConfigNode::parse(settings_yaml, "conformance settings");
    const auto same_variables = [&](const Plant& plant, const char* how) {
      if (detail::names_of(plant.states()) != detail::names_of(reference.states()) ||
          detail::names_of(plant.inputs()) != detail::names_of(reference.inputs()) ||
          detail::names_of(plant.disturbances()) != detail::names_of(reference.disturbances()) ||
          detail::names_of(plant.parameters()) != detail::names_of(reference.parameters()) ||
          plant.default_initial_state() != reference.default_initial_state() ||
          plant.nominal_inputs() != reference.nominal_inputs() ||
          plant.default_parameters() != reference.default_parameters())
        report.fail() << "the plant loaded " << how << " declares other variables or defaults";
    };
    const auto by_name = loader.create_plant(name, PlantArgs{settings});
    same_variables(*by_name, "by name");
    const auto by_path = loader.create_plant(info.file.string(), PlantArgs{settings});
    same_variables(*by_path, "by path");
  } catch (const std::exception& e) {
    report.fail() << "loading '" << name << "': " << e.what();
  }
  return report.result();
}

namespace detail {

// `yaml` (a mapping, flow or block) with the key conformance_unknown_key added.
inline std::string with_unknown_key(const std::string& yaml) {
  constexpr std::string_view kKey = "conformance_unknown_key: 1";
  const auto first = yaml.find_first_not_of(" \t\r\n");
  const auto last = yaml.find_last_not_of(" \t\r\n");
  if (first == std::string::npos)
    return "{" + std::string(kKey) + "}";
  if (yaml[first] == '{' && yaml[last] == '}') {
    const std::string inner = yaml.substr(first + 1, last - first - 1);
    const bool empty = inner.find_first_not_of(" \t\r\n") == std::string::npos;
    return "{" + std::string(kKey) + (empty ? "" : ", " + inner) + "}";
  }
  return yaml + "\n" + std::string(kKey) + "\n";
}

}  // namespace detail

/// make(settings) creates the plant (through a loader, or directly). With `settings_yaml` plus
/// the key conformance_unknown_key, it must throw a ConfigError that names that key
/// (ConfigNode::allow_only does that), whatever the plant's other keys require.
template <class Make>
::testing::AssertionResult check_refuses_unknown_settings(Make make,
                                                          const std::string& settings_yaml = "{}") {
  const ConfigNode settings =
      ConfigNode::parse(detail::with_unknown_key(settings_yaml), "conformance settings");
  try {
    make(settings);
  } catch (const ConfigError& e) {
    if (std::string_view(e.what()).find("conformance_unknown_key") == std::string_view::npos)
      return ::testing::AssertionFailure()
             << "the ConfigError does not name the unknown key: " << e.what();
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "expected a ConfigError, got: " << e.what();
  }
  return ::testing::AssertionFailure()
         << "an unknown settings key was accepted (call settings.allow_only({...}) in the "
            "constructor)";
}

namespace detail {

struct EpisodeOutcome {
  std::vector<double> states;  // after each interval, steps x n
  std::string error;           // empty unless the integration threw
};

inline std::vector<double> episode_inputs(const Plant& plant, const Options& options,
                                          std::size_t episode) {
  Random random(derive_seed(options.seed, {episode}));
  std::vector<double> inputs;
  for (std::size_t k = 0; k < options.steps; ++k) {
    for (const auto& u : plant.inputs()) {
      const double move = options.input_excursion * (u.upper - u.lower) * random.uniform(-1, 1);
      inputs.push_back(std::clamp(u.nominal + move, u.lower, u.upper));
    }
  }
  return inputs;
}

inline EpisodeOutcome run_episode(const Plant& plant, IntegrationMethod method,
                                  const Options& options, const std::vector<double>& inputs) {
  EpisodeOutcome outcome;
  try {
    IntegratorSettings settings;
    settings.method = method;
    const auto integrator = make_integrator(plant, settings);
    std::vector<double> x = plant.default_initial_state();
    const std::vector<double> d = plant.nominal_disturbances();
    const std::vector<double> p = plant.default_parameters();
    const std::size_t m = plant.input_count();
    for (std::size_t k = 0; k < options.steps; ++k) {
      const std::span<const double> u(inputs.data() + k * m, m);
      integrator->advance({u, d, p}, static_cast<double>(k) * options.dt, options.dt, x);
      outcome.states.insert(outcome.states.end(), x.begin(), x.end());
    }
  } catch (const std::exception& e) {
    outcome.error = e.what();
  } catch (...) {
    outcome.error = "an exception that is not a std::exception";
  }
  return outcome;
}

inline bool same_outcome(const EpisodeOutcome& a, const EpisodeOutcome& b) {
  return a.error == b.error && a.states.size() == b.states.size() &&
         std::equal(a.states.begin(), a.states.end(), b.states.begin(), same_bits);
}

}  // namespace detail

/// One plant object, `threads` episodes (random input sequences inside the bounds, from the
/// defaults) per method: run one after another, then on `threads` std::threads released together,
/// each thread running every episode in a rotated order. Every concurrent trajectory must equal
/// the sequential one bit for bit, and no episode may fail to integrate.
inline ::testing::AssertionResult check_concurrent_episodes(const Plant& plant,
                                                            const Options& options) {
  detail::Report report;
  const std::size_t count = std::max<std::size_t>(options.threads, 1);
  std::vector<std::vector<double>> inputs;
  for (std::size_t e = 0; e < count; ++e)
    inputs.push_back(detail::episode_inputs(plant, options, e));
  for (const IntegrationMethod method : options.methods) {
    const std::string method_label(method_name(method));
    std::vector<detail::EpisodeOutcome> alone;
    for (std::size_t e = 0; e < count; ++e) {
      alone.push_back(detail::run_episode(plant, method, options, inputs[e]));
      if (!alone.back().error.empty())
        report.fail() << method_label << ", episode " << e << " (run alone): " << alone.back().error
                      << " (Options::dt, steps and methods choose what "
                      << "is integrated)";
    }
    // together[t][e]: episode e as run by thread t.
    std::vector<std::vector<detail::EpisodeOutcome>> together(
        count, std::vector<detail::EpisodeOutcome>(count));
    std::latch start(static_cast<std::ptrdiff_t>(count));
    {
      std::vector<std::jthread> workers;
      workers.reserve(count);
      try {
        for (std::size_t t = 0; t < count; ++t) {
          workers.emplace_back([&, t] {
            start.arrive_and_wait();
            for (std::size_t r = 0; r < count; ++r) {
              const std::size_t e = (t + r) % count;
              together[t][e] = detail::run_episode(plant, method, options, inputs[e]);
            }
          });
        }
      } catch (const std::system_error& e) {
        // Release the threads already waiting, so the joins below return.
        start.count_down(static_cast<std::ptrdiff_t>(count - workers.size()));
        report.fail() << "cannot start " << count << " threads: " << e.what();
        return report.result();
      }
    }
    for (std::size_t t = 0; t < count; ++t) {
      for (std::size_t e = 0; e < count; ++e) {
        if (detail::same_outcome(together[t][e], alone[e]))
          continue;
        const auto& a = alone[e].states;
        const auto& b = together[t][e].states;
        std::size_t first = 0;
        while (first < a.size() && first < b.size() && detail::same_bits(a[first], b[first]))
          ++first;
        report.fail() << method_label << ", episode " << e << " on thread " << t
                      << " differs from the same episode run alone"
                      << (together[t][e].error.empty() ? "" : ": " + together[t][e].error)
                      << " (first difference at value " << first << " of " << a.size() << ")";
      }
    }
  }
  return report.result();
}

namespace detail {

template <class Traits>
Options options_of() {
  if constexpr (requires { Traits::options(); }) {
    return Traits::options();
  } else {
    return Options{};
  }
}

template <class Traits>
std::string name_of() {
  const Options options = options_of<Traits>();
  if (!options.name.empty())
    return options.name;
  const std::string plugin = Traits::plugin();
  return is_path(plugin) ? name_from_file(plugin) : plugin;
}

}  // namespace detail

/// Names each instantiation's tests after the plugin: Prefix/PlantConformance/<name>.Check.
struct PlantName {
  template <class Traits>
  static std::string GetName(int) {
    std::string name = detail::name_of<Traits>();
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c)))
        c = '_';
    }
    return name;
  }
};

namespace suite {

template <class Traits>
class PlantConformance : public ::testing::Test {
 protected:
  struct Loaded {
    Options options;
    PluginLoader loader;
    ConfigNode settings = ConfigNode::parse("{}", "conformance settings");
    PluginPtr<Plant> plant;
    std::vector<OperatingPoint> points;
    std::string error;
  };

  static void SetUpTestSuite() {
    loaded_ = std::make_unique<Loaded>();
    loaded_->options = detail::options_of<Traits>();
    try {
      for (const auto& directory : loaded_->options.plugin_directories)
        loaded_->loader.add_directory(directory);
      // A plugin given by path is also looked for by name in its own folder.
      if (detail::is_path(Traits::plugin()))
        loaded_->loader.add_directory(std::filesystem::path(Traits::plugin()).parent_path());
      loaded_->settings = ConfigNode::parse(loaded_->options.settings, "conformance settings");
      loaded_->plant = loaded_->loader.create_plant(Traits::plugin(), PlantArgs{loaded_->settings});
      loaded_->points = sample_points(*loaded_->plant, loaded_->options);
    } catch (const std::exception& e) {
      loaded_->error = e.what();
    }
  }
  static void TearDownTestSuite() { loaded_.reset(); }

  void SetUp() override {
    ASSERT_TRUE(loaded_->plant) << "cannot load plant plugin '" << Traits::plugin()
                                << "': " << loaded_->error;
  }

  const Plant& plant() const { return *loaded_->plant; }
  const Options& options() const { return loaded_->options; }
  const std::vector<OperatingPoint>& points() const { return loaded_->points; }
  PluginLoader& loader() const { return loaded_->loader; }

 private:
  inline static std::unique_ptr<Loaded> loaded_;
};

TYPED_TEST_SUITE_P(PlantConformance);

TYPED_TEST_P(PlantConformance, NamesArePlainAndUnique) {
  EXPECT_TRUE(check_names(this->plant()));
}

TYPED_TEST_P(PlantConformance, EveryVariableHasAUnit) {
  EXPECT_TRUE(check_units(this->plant()));
}

TYPED_TEST_P(PlantConformance, BoundsHoldTheirDefaults) {
  EXPECT_TRUE(check_bounds(this->plant()));
}

TYPED_TEST_P(PlantConformance, SizesAgree) {
  EXPECT_TRUE(check_sizes(this->plant()));
}

TYPED_TEST_P(PlantConformance, DerivativesAreFinite) {
  EXPECT_TRUE(check_derivatives(this->plant(), this->points()));
}

TYPED_TEST_P(PlantConformance, DerivativesDoNotAllocate) {
  if (!allocation_counter_works())
    GTEST_SKIP() << "no allocation counter in this executable (define "
                    "GAINSCHED_PLANT_CONFORMANCE_COUNT_ALLOCATIONS in one of its files)";
  EXPECT_TRUE(check_no_allocation(this->plant(), this->points()));
}

TYPED_TEST_P(PlantConformance, JacobianMatchesFiniteDifferences) {
  if (!this->plant().has_jacobian())
    GTEST_SKIP() << "has_jacobian() is false";
  EXPECT_TRUE(check_jacobian(this->plant(), this->points(), this->options().jacobian_rtol,
                             this->options().jacobian_atol));
}

TYPED_TEST_P(PlantConformance, InputJacobianMatchesFiniteDifferences) {
  if (!this->plant().has_input_jacobian())
    GTEST_SKIP() << "has_input_jacobian() is false";
  EXPECT_TRUE(check_input_jacobian(this->plant(), this->points(), this->options().jacobian_rtol,
                                   this->options().jacobian_atol));
}

TYPED_TEST_P(PlantConformance, LoadsByNameAndByPath) {
  EXPECT_TRUE(check_loading(this->loader(), detail::name_of<TypeParam>(), this->options().settings,
                            this->plant()));
}

TYPED_TEST_P(PlantConformance, RefusesUnknownSettings) {
  if (!this->options().refuses_unknown_settings)
    GTEST_SKIP() << "Options::refuses_unknown_settings is false";
  EXPECT_TRUE(check_refuses_unknown_settings(
      [this](const ConfigNode& settings) {
        return this->loader().create_plant(TypeParam::plugin(), PlantArgs{settings});
      },
      this->options().settings));
}

TYPED_TEST_P(PlantConformance, ConcurrentEpisodesMatchSequentialOnes) {
  EXPECT_TRUE(check_concurrent_episodes(this->plant(), this->options()));
}

REGISTER_TYPED_TEST_SUITE_P(PlantConformance, NamesArePlainAndUnique, EveryVariableHasAUnit,
                            BoundsHoldTheirDefaults, SizesAgree, DerivativesAreFinite,
                            DerivativesDoNotAllocate, JacobianMatchesFiniteDifferences,
                            InputJacobianMatchesFiniteDifferences, LoadsByNameAndByPath,
                            RefusesUnknownSettings, ConcurrentEpisodesMatchSequentialOnes);
// An executable may include this header for the check functions alone.
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(PlantConformance);

}  // namespace suite
}  // namespace gs::conformance

/// Instantiates the suite for one or more traits types; use at global scope. The alias is taken
/// where the macro stands, so a traits type's name cannot be captured by one in gs::.
#define GAINSCHED_PLANT_CONFORMANCE(Prefix, ...)                                    \
  using gainsched_plant_conformance_types_##Prefix = ::testing::Types<__VA_ARGS__>; \
  namespace gs::conformance::suite {                                                \
  INSTANTIATE_TYPED_TEST_SUITE_P(Prefix, PlantConformance,                          \
                                 ::gainsched_plant_conformance_types_##Prefix,      \
                                 ::gs::conformance::PlantName);                     \
  }                                                                                 \
  static_assert(true, "a ';' after GAINSCHED_PLANT_CONFORMANCE(...) is expected")

// The allocation counter, in the one file that asks for it. malloc itself is interposed (not
// operator new, which calls it) because Eigen allocates through malloc; the plugin, loaded later,
// binds to the executable's definition.
#ifdef GAINSCHED_PLANT_CONFORMANCE_COUNT_ALLOCATIONS
#if GAINSCHED_UNDER_SANITIZER
// Under a sanitizer, malloc is the sanitizer's and must stay so: count through its hook instead.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace gs::conformance::detail {
inline void count_allocation(const volatile void*, std::size_t) {
  if (counting_allocations)
    ++allocations;
}
inline void ignore_free(const volatile void*) {}
inline const bool allocation_hooks_installed =
    (allocation_counter_installed =
         __sanitizer_install_malloc_and_free_hooks(count_allocation, ignore_free) != 0);
}  // namespace gs::conformance::detail
#else
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* pointer, std::size_t size) noexcept;

void* malloc(std::size_t size) noexcept {
  if (gs::conformance::detail::counting_allocations)
    ++gs::conformance::detail::allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  if (gs::conformance::detail::counting_allocations)
    ++gs::conformance::detail::allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  if (gs::conformance::detail::counting_allocations)
    ++gs::conformance::detail::allocations;
  return __libc_realloc(pointer, size);
}
}
namespace gs::conformance::detail {
inline const bool allocation_malloc_installed = (allocation_counter_installed = true);
}  // namespace gs::conformance::detail
#endif
#endif
