#include "analyze_command.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "analyze_linear.hpp"
#include "command_options.hpp"
#include "commands.hpp"
#include "design_command.hpp"
#include "gainsched/csv.hpp"
#include "gainsched/engine/analysis/steady_state.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/study/plots.hpp"
#include "gainsched/error.hpp"
#include "gainsched/version.hpp"
#include "output.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

std::string quoted(const std::string& s) {
  return "\"" + s + "\"";
}

/// The curves of the steady-state figure as gnuplot datablocks $curve0, $curve1, ...: one per
/// value of the second swept input (one in all for a 1-D sweep), each holding the first swept
/// input and every plotted output, in grid order, NaN where the point did not settle (a gap in
/// the line). A curve's points must be consecutive rows: picking them out of the whole CSV, with
/// NaN on the other curves' rows, broke every line after each point and drew nothing.
std::string steady_state_curves(const Plant& plant, const SteadyStateAnalysis& analysis,
                                const std::vector<SweepPoint>& points) {
  const std::size_t x_input = analysis.sweep.front().input;
  const std::size_t curve_count = analysis.sweep.size() == 1 ? 1 : analysis.sweep[1].values.size();
  std::vector<std::string> curves(curve_count);
  for (std::size_t c = 0; c < curve_count; ++c) {
    curves[c] = fmt::format("$curve{} << EOD\n{}", c, plant.inputs()[x_input].name);
    for (const std::size_t output : analysis.outputs)
      curves[c] += "," + plant.states()[output].name;
    curves[c] += "\n";
  }
  // The first axis varies slowest: point i is on curve i % (values of the second axis).
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::string& curve = curves[i % curve_count];
    curve += fmt::format("{:.17g}", points[i].inputs[x_input]);
    for (const std::size_t output : analysis.outputs) {
      curve += points[i].result.converged ? fmt::format(",{:.17g}", points[i].result.state[output])
                                          : std::string(",NaN");
    }
    curve += "\n";
  }
  std::string s;
  for (const auto& curve : curves)
    s += curve + "EOD\n";
  return s;
}

/// The gnuplot commands of the steady-state figure: one panel per output against the first
/// swept input; with a second swept input, one curve per value of it (steady_state_curves()).
std::string steady_state_panels(const Plant& plant, const SteadyStateAnalysis& analysis) {
  const SweepAxis& x_axis = analysis.sweep.front();
  const InputInfo& x_info = plant.inputs()[x_axis.input];
  std::string held;
  for (std::size_t i = 0; i < plant.input_count(); ++i) {
    bool swept = false;
    for (const auto& axis : analysis.sweep)
      swept = swept || axis.input == i;
    if (!swept) {
      held += fmt::format("{}{} = {:g}", held.empty() ? "" : ", ", plant.inputs()[i].name,
                          analysis.conditions.inputs[i]);
    }
  }
  std::string s = fmt::format("set multiplot layout {},1 title {}\n", analysis.outputs.size(),
                              quoted(fmt::format("Steady states against {}{}", x_info.name,
                                                 held.empty() ? "" : " (" + held + ")")));
  s += fmt::format("set xlabel {}\n", quoted(fmt::format("{} [{}]", x_info.name, x_info.unit)));
  for (std::size_t k = 0; k < analysis.outputs.size(); ++k) {
    const StateInfo& y = plant.states()[analysis.outputs[k]];
    s += fmt::format("set ylabel {}\n", quoted(fmt::format("{} [{}]", y.name, y.unit)));
    if (analysis.sweep.size() == 1) {
      s += fmt::format(
          "plot $curve0 using 1:{} with linespoints pt 7 ps 0.4 lw 2 lc rgb \"#1f77b4\" "
          "title {}\n",
          k + 2, quoted(y.name));
      continue;
    }
    const SweepAxis& curves = analysis.sweep[1];
    const std::string& curve_name = plant.inputs()[curves.input].name;
    std::string plots;
    for (std::size_t c = 0; c < curves.values.size(); ++c) {
      plots +=
          fmt::format("{}$curve{} using 1:{} with lines lw 2 title {}", plots.empty() ? "" : ", ",
                      c, k + 2, quoted(fmt::format("{} = {:g}", curve_name, curves.values[c])));
    }
    s += "plot " + plots + "\n";
  }
  return s + "unset multiplot\n";
}

/// Writes steady_states.gp (the figure's data and commands, kept next to the CSV) and, when
/// gnuplot is installed, draws PNG and SVG from it; returns a problem or "".
std::string draw_steady_states(const Plant& plant, const SteadyStateAnalysis& analysis,
                               const std::vector<SweepPoint>& points, const fs::path& out) {
  const fs::path png = path_inside(out, "steady_states.png");
  const fs::path svg = path_inside(out, "steady_states.svg");
  const std::string panels = steady_state_panels(plant, analysis);
  const int height = 300 * static_cast<int>(analysis.outputs.size()) + 60;
  std::string script =
      "set datafile separator \",\"\nset datafile columnheaders\nset grid\n"
      "set key top left\n";
  script += steady_state_curves(plant, analysis, points);
  script += fmt::format("set terminal pngcairo size 900,{} font \",10\"\nset output {}\n", height,
                        quoted(png.string()));
  script += panels;
  script += fmt::format("set terminal svg size 900,{} dynamic\nset output {}\n", height,
                        quoted(svg.string()));
  script += panels + "set output\n";
  const fs::path script_file = path_inside(out, "steady_states.gp");
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) {
    write_file_atomically(script_file, script);
    return "gnuplot is not installed (Debian package gnuplot-nox); no plot was drawn";
  }
  std::string problem;
  run_gnuplot(script_file, script, {png, svg}, false, problem);
  return problem;
}

/// "Tc = 300, Fin = 100": the swept inputs at one point.
std::string point_name(const Plant& plant, const SteadyStateAnalysis& analysis,
                       const SweepPoint& point) {
  std::string name;
  for (const auto& axis : analysis.sweep) {
    name += fmt::format("{}{} = {:g}", name.empty() ? "" : ", ", plant.inputs()[axis.input].name,
                        point.inputs[axis.input]);
  }
  return name;
}

int analyze_steady_state(const Experiment& experiment, const SteadyStateAnalysis& analysis,
                         const fs::path& out, bool force) {
  const Plant& plant = experiment.plant();
  const OutputClaim claim = prepare_output(
      out, {"steady_states.csv", "steady_states.gp", "steady_states.png", "steady_states.svg"},
      force);
  const std::vector<SweepPoint> points =
      sweep_steady_states(plant, analysis.initial_state, analysis.conditions, analysis.sweep,
                          analysis.options, analysis.continuation);

  std::vector<std::string> header;
  for (const auto& u : plant.inputs())
    header.push_back(u.name);
  for (const auto& x : plant.states())
    header.push_back(x.name);
  for (const char* column : {"converged", "residual", "time"})
    header.emplace_back(column);
  std::string csv = csv_row(header);
  std::size_t unsettled = 0;
  for (const auto& point : points) {
    for (const double u : point.inputs)
      csv += fmt::format("{:.17g},", u);
    for (const double x : point.result.state)
      csv += fmt::format("{:.17g},", x);
    csv += fmt::format("{},{:.6g},{:.10g}\n", point.result.converged ? 1 : 0, point.result.residual,
                       point.result.time);
    if (!point.result.converged) {
      if (unsettled < 3) {
        std::fprintf(stderr, "warning: %s\n",
                     fmt::format("no steady state at {}: {}", point_name(plant, analysis, point),
                                 point.result.problem)
                         .c_str());
      }
      ++unsettled;
    }
  }
  write_file_atomically(path_inside(out, "steady_states.csv"), csv);
  const std::string problem = draw_steady_states(plant, analysis, points, out);
  if (!problem.empty())
    std::fprintf(stderr, "warning: %s\n", problem.c_str());
  std::printf(
      "%s\n",
      fmt::format("{} steady states of plant '{}'{}", points.size(), experiment.plant_plugin(),
                  unsettled == 0 ? std::string()
                                 : fmt::format(" ({} did not settle: converged = 0 in the "
                                               "CSV, left out of the plot)",
                                               unsettled))
          .c_str());
  std::printf("results in %s\n", out.string().c_str());
  return 0;
}

std::string matrix_text(const Eigen::MatrixXd& m, const std::vector<std::string>& rows,
                        const std::vector<std::string>& columns) {
  std::string s = fmt::format("{:>8}", "");
  for (const auto& c : columns)
    s += fmt::format(" {:>14}", c);
  s += "\n";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    s += fmt::format("{:>8}", rows[static_cast<std::size_t>(i)]);
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      s += fmt::format(" {:>14.6g}", m(i, j) + 0.0);  // + 0.0: no "-0"
    s += "\n";
  }
  return s;
}

nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

int analyze_rga(const Experiment& experiment, const RgaAnalysis& analysis, const fs::path& out,
                bool force) {
  const Plant& plant = experiment.plant();
  if (analysis.gains.outputs.size() != analysis.gains.inputs.size()) {
    throw ConfigError(fmt::format(
        "analysis.rga: the RGA needs as many outputs as inputs, found {} output(s) (the "
        "controlled variables) and {} input(s) (every input); say which in analysis.rga.outputs "
        "and analysis.rga.inputs",
        analysis.gains.outputs.size(), analysis.gains.inputs.size()));
  }
  const OutputClaim claim = prepare_output(out, {"rga.json"}, force);
  const GainMatrix gains = gain_matrix(plant, analysis.initial_state, analysis.conditions,
                                       analysis.gains, analysis.options);
  const Eigen::MatrixXd rga = relative_gain_array(gains.gain);
  const std::vector<std::size_t> pairing = suggest_pairing(rga);

  std::vector<std::string> outputs, inputs;
  for (const std::size_t i : analysis.gains.outputs)
    outputs.push_back(plant.states()[i].name);
  for (const std::size_t j : analysis.gains.inputs)
    inputs.push_back(plant.inputs()[j].name);
  nlohmann::json operating_inputs, operating_state, pairs = nlohmann::json::array();
  for (std::size_t i = 0; i < plant.input_count(); ++i) {
    operating_inputs[plant.inputs()[i].name] = analysis.conditions.inputs[i];
  }
  for (std::size_t i = 0; i < plant.state_count(); ++i) {
    operating_state[plant.states()[i].name] = gains.operating_point.state[i];
  }
  std::string pairing_text;
  for (std::size_t i = 0; i < pairing.size(); ++i) {
    const double lambda = rga(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(pairing[i]));
    pairs.push_back({{"output", outputs[i]}, {"input", inputs[pairing[i]]}, {"lambda", lambda}});
    pairing_text += fmt::format("  {} <- {} (lambda = {:.6g}){}\n", outputs[i], inputs[pairing[i]],
                                lambda, lambda < 0.0 ? "  warning: negative relative gain" : "");
  }
  const auto& horizon = analysis.gains.horizon;
  const nlohmann::json result{
      {"gainsched_version", kVersion},
      {"experiment", experiment.name()},
      {"outputs", outputs},
      {"inputs", inputs},
      {"operating_point", {{"inputs", operating_inputs}, {"state", operating_state}}},
      {"method", horizon ? fmt::format("response {} time units after a step of each input, from "
                                       "the operating point's steady state; central differences",
                                       *horizon)
                         : std::string("steady-state gains; central differences")},
      {"horizon", horizon ? nlohmann::json(*horizon) : nlohmann::json(nullptr)},
      {"relative_step", analysis.gains.relative_step},
      {"input_steps", gains.input_steps},
      {"gain", matrix_json(gains.gain)},
      {"rga", matrix_json(rga)},
      {"pairing", pairs}};
  write_file_atomically(path_inside(out, "rga.json"), result.dump(2) + "\n");

  std::printf("%s", fmt::format("{} of plant '{}' at {}\n",
                                horizon ? fmt::format("gains after a horizon of {}", *horizon)
                                        : std::string("steady-state gains"),
                                experiment.plant_plugin(), operating_inputs.dump())
                        .c_str());
  std::printf("gain matrix K (outputs x inputs):\n%s",
              matrix_text(gains.gain, outputs, inputs).c_str());
  std::printf("relative gain array K .* inv(K)^T:\n%s", matrix_text(rga, outputs, inputs).c_str());
  std::printf("suggested pairing:\n%s", pairing_text.c_str());
  std::printf("results in %s\n", out.string().c_str());
  return 0;
}

// The analyses, in the order of `analyze --help`.
const std::vector<std::string> kAnalyses{"steady-state", "rga",    "operating-points",
                                         "optimal",      "linear", "estimate"};

int analyze(const AnalyzeOptions& options, DesignOptions operating_points) {
  if (options.what == "operating-points") {
    operating_points.experiment = options.experiment;
    operating_points.out = options.out;
    operating_points.force = options.force;
    return analyze_operating_points(operating_points);
  }
  if (options.what == "optimal")
    return analyze_optimal(options);
  if (options.what == "estimate")
    return analyze_estimate(options);
  if (options.what == "linear") {
    operating_points.experiment = options.experiment;
    operating_points.out = options.out;
    operating_points.force = options.force;
    return analyze_linear(operating_points);
  }
  if (options.what != "steady-state" && options.what != "rga") {
    throw ConfigError(
        fmt::format("analyze: unknown analysis '{}' (steady-state or rga)", options.what));
  }
  const auto experiment = Experiment::load(options.experiment);
  const AnalysisSettings settings = analysis_settings(*experiment);
  const fs::path out = options.out.empty()
                           ? default_output_folder(experiment->name(), "analyze-" + options.what)
                           : fs::path(options.out);
  if (options.what == "rga")
    return analyze_rga(*experiment, settings.rga, out, options.force);
  return analyze_steady_state(*experiment, settings.steady_state, out, options.force);
}

}  // namespace

void register_analyze(CommandRegistry& commands) {
  struct Options {
    AnalyzeOptions analysis;
    DesignOptions operating_points;
  };
  const auto options = std::make_shared<Options>();
  CLI::App& command = commands.add(
      "analyze",
      "Steady states over a grid of inputs, the gain matrix and RGA of the plant, the operating "
      "points of a gain schedule, the optimal bound of a scenario, or the linear analysis (loop "
      "margins) of a PID-type controller at an operating point, or an estimator replayed on a "
      "recorded trajectory",
      [options] { return analyze(options->analysis, options->operating_points); });
  const std::vector<std::string> first(kAnalyses.begin(), kAnalyses.end() - 1);
  command
      .add_option("analysis", options->analysis.what,
                  fmt::format("{} or {}", fmt::join(first, ", "), kAnalyses.back()))
      ->required()
      ->check(CLI::IsMember(kAnalyses));
  command.add_option("experiment", options->analysis.experiment, "Experiment file (YAML)")
      ->required();
  command.add_option("--out", options->analysis.out, "Output folder")->check(folder());
  command.add_flag("--force", options->analysis.force, "Overwrite existing results");
  command.add_option("--scenario", options->analysis.scenario,
                     "optimal: the scenario (default: the simulate section's)");
  command.add_option("--integrator", options->analysis.integrator,
                     "optimal: the model's integrator, auto (the default: chosen from the plant) "
                     "or a method");
  command.add_option("--hold", options->analysis.hold,
                     "optimal: NAME=VALUE, an input held at VALUE over the whole scenario "
                     "(repeatable)");
  command.add_option("--starts", options->analysis.starts,
                     "optimal: constant (Ipopt from the constant guess alone) or steady_states "
                     "(the default: from each steady-state branch too, the best kept)");
  command.add_option("--trajectory", options->analysis.trajectory,
                     "estimate: the recorded trajectory.csv");
  command.add_option("--estimator", options->analysis.estimator,
                     "estimate: the estimator plugin (default: ekf)");
  command.add_option("--settings", options->analysis.settings,
                     "estimate: a YAML file holding the estimator's settings");
  command
      .add_option("--measure", options->analysis.measure,
                  "estimate: the measured states (default: every state)")
      ->delimiter(',');
  command
      .add_option("--sensor-noise", options->analysis.sensor_noise,
                  "estimate: the standard deviation of each measured state's sensor noise "
                  "(default: the loop's noise)")
      ->delimiter(',');
  command.add_option("--seed", options->analysis.seed, "estimate: the sensor noise's seed")
      ->check(whole_number(0, kAnySeed, "a seed"));
  add_design_request_options(command, options->operating_points, false);
  command.add_flag("--plot", options->operating_points.plot,
                   "linear: also draw bode.png and step_responses.png with gnuplot");
}

}  // namespace gs::cli
