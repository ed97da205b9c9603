#include "analyze_linear.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/engine/design/linear_analysis.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/error.hpp"
#include "output.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

std::map<std::string, double> parse_at(const std::vector<std::string>& entries) {
  std::map<std::string, double> at;
  for (const auto& entry : entries) {
    const std::size_t equals = entry.find('=');
    char* end = nullptr;
    errno = 0;
    const std::string text = equals == std::string::npos ? "" : entry.substr(equals + 1);
    const double value = std::strtod(text.c_str(), &end);
    if (equals == 0 || equals == std::string::npos || text.empty() || errno != 0 ||
        end != text.c_str() + text.size() || !std::isfinite(value)) {
      throw ConfigError(fmt::format("--at '{}': expected VARIABLE=VALUE, e.g. --at Cb=0.7", entry));
    }
    at[entry.substr(0, equals)] = value;
  }
  return at;
}

}  // namespace

int analyze_linear(const DesignOptions& options) {
  const auto experiment = Experiment::load(options.experiment);
  if (options.controller.empty()) {
    throw ConfigError(
        "analyze linear needs --controller NAME: a controller with loops: (pid, gain_table, "
        "cirl) whose loops are analysed");
  }
  const fs::path out = options.out.empty()
                           ? default_output_folder(experiment->name(), "analyze-linear")
                           : fs::path(options.out);
  const OutputClaim claim =
      options.plot ? prepare_output(out,
                                    {"linear.json", "margins.csv", "bode.gp", "bode.png",
                                     "step_responses.gp", "step_responses.png"},
                                    options.force)
                   : prepare_output(out, {"linear.json", "margins.csv"}, options.force);
  const design::ControllerLinearAnalysis analysis =
      design::analyse_controller_at(*experiment, options.controller, parse_at(options.at));
  const Plant& plant = experiment->plant();
  std::vector<std::string> names, values, where;
  for (std::size_t l = 0; l < analysis.setup.loops.size(); ++l) {
    names.push_back(analysis.setup.loops[l].measured + "_sp");
    values.push_back(fmt::format("{:.12g}", analysis.point.targets[l]));
    where.push_back(
        fmt::format("{} = {:g}", analysis.setup.loops[l].measured, analysis.point.targets[l]));
  }
  write_file_atomically(path_inside(out, "linear.json"),
                        design::controller_linear_json(*experiment, analysis));
  write_file_atomically(
      path_inside(out, "margins.csv"),
      design::margins_csv_header(names) + design::margins_csv_rows(values, analysis.loops));
  const std::string unit(plant.time_unit());
  const std::string per = unit.empty() ? "rad/time" : "rad/" + unit;
  std::printf("%s\n",
              fmt::format("linear analysis of controller '{}' at {} (plant '{}', dt = "
                          "{:g}{}, sampled with a zero-order hold)",
                          options.controller, fmt::join(where, ", "), experiment->plant_plugin(),
                          experiment->loop().dt, unit.empty() ? "" : " " + unit)
                  .c_str());
  for (const auto& loop : analysis.loops) {
    const auto& m = loop.analysis.margins;
    const double dt = experiment->loop().dt;
    std::printf(
        "%s\n",
        fmt::format(
            "  {} <- {}: kp = {:.4g}, tau_i = {:.4g}, tau_d = {:.4g}\n"
            "    gain margin {}, phase margin {}, delay margin {}, Ms = {:.3g} (at {:.4g} {}); "
            "closed loop {} (spectral radius {:.6f})",
            loop.measured, loop.input, loop.gains.kp, loop.gains.tau_i, loop.gains.tau_d,
            std::isfinite(m.gain_margin)
                ? fmt::format("{:.3g} ({:.3g} dB) at {:.4g} {}", m.gain_margin,
                              20.0 * std::log10(m.gain_margin), m.phase_crossover, per)
                : std::string("none (no phase crossover)"),
            std::isfinite(m.phase_margin_deg)
                ? fmt::format("{:.3g} deg at {:.4g} {}", m.phase_margin_deg, m.gain_crossover, per)
                : std::string("none (no gain crossover)"),
            std::isfinite(m.delay_margin)
                ? fmt::format("{:.4g}{} ({:.3g} steps)", m.delay_margin,
                              unit.empty() ? "" : " " + unit, m.delay_margin / dt)
                : std::string("none"),
            m.sensitivity_peak, m.sensitivity_peak_frequency, per,
            m.closed_loop_stable ? "stable" : "UNSTABLE", m.spectral_radius)
            .c_str());
  }
  if (options.plot) {
    std::string problem;
    design::write_linear_plots({""}, {analysis.loops}, unit, out, problem);
    if (!problem.empty())
      std::fprintf(stderr, "warning: %s\n", problem.c_str());
  }
  std::printf("results in %s\n", out.string().c_str());
  return 0;
}

}  // namespace gs::cli
