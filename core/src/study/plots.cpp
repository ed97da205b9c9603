#include "gainsched/engine/study/plots.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>

#include <fmt/format.h>

#include "constraint_overlay.hpp"
#include "gainsched/csv.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/loop/trajectory.hpp"
#include "robustness.hpp"
#include "statistics.hpp"

namespace gs {

namespace fs = std::filesystem;

namespace {

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                    "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

const char* colour(std::size_t i) {
  return kColours[i % std::size(kColours)];
}

std::string quoted(const std::string& s) {
  return "\"" + s + "\"";
}

/// What a band shows: a spread over the seeds of a study, or the one rollout it has.
std::string spread_title(std::size_t rollouts) {
  return rollouts > 1 ? "median and range over seeds" : "one rollout";
}

/// The rollouts (one per seed) of `controller` on `scenario`.
std::vector<const Trajectory*> rollouts(const StudyResult& result, const std::string& controller,
                                        const std::string& scenario) {
  std::vector<const Trajectory*> found;
  for (const auto& e : result.evaluations) {
    if (e.controller == controller && e.scenario == scenario && e.first_rollout.rows() > 0) {
      found.push_back(&e.first_rollout);
    }
  }
  return found;
}

/// A CSV of t_start, t_end and, per column, its median, min and max over the rollouts.
void write_band(const fs::path& file, const std::vector<const Trajectory*>& runs,
                const std::vector<std::string>& columns, double dt) {
  std::vector<std::string> header{"t_start", "t_end"};
  for (const auto& c : columns) {
    for (const char* statistic : {"_med", "_min", "_max"})
      header.push_back(c + statistic);
  }
  std::string text = csv_row(header);
  std::size_t rows = runs.front()->rows();
  for (const auto* r : runs)
    rows = std::min(rows, r->rows());
  for (std::size_t row = 0; row < rows; ++row) {
    // Each sub-episode restarts the clock; the row index lays them end to end.
    const double t = static_cast<double>(row) * dt;
    text += fmt::format("{:.10g},{:.10g}", t, t + dt);
    for (const auto& c : columns) {
      std::vector<double> values;
      for (const auto* r : runs)
        values.push_back(r->at(row, r->column(c)));
      const detail::Spread s = detail::spread_of(values);
      text += fmt::format(",{:.10g},{:.10g},{:.10g}", s.median, s.min, s.max);
    }
    text += "\n";
  }
  write_file_atomically(file, text);
}

/// What a panel draws of the constraints on its variable: the shaded stretches (gnuplot
/// objects, set before the plot) and the limit lines (plot elements).
struct Overlay {
  std::string objects;
  std::string elements;
};

/// The overlay of the level limits on `variable` (a state or an input) in `scenario`: its limit
/// segments written to a CSV in `data` and drawn as dashed lines, and each controller's violated
/// stretches (over its rollouts) shaded in its colour behind the curves.
Overlay constraint_overlay(const Scenario& scenario, ConstrainedKind kind,
                           const std::string& variable,
                           const std::vector<std::vector<const Trajectory*>>& runs, double dt,
                           const fs::path& data) {
  Overlay overlay;
  std::string limits = "t_start,t_end,limit\n";
  bool any = false;
  std::size_t object = 0;
  for (std::size_t c = 0; c < scenario.constraints.size(); ++c) {
    const Constraint& constraint = scenario.constraints[c];
    if (constraint.kind != kind || constraint.name != variable)
      continue;
    for (const auto& segment : detail::limit_segments(scenario, c, dt)) {
      limits +=
          fmt::format("{:.10g},{:.10g},{:.10g}\n", segment.t_start, segment.t_end, segment.value);
      any = true;
    }
    for (std::size_t i = 0; i < runs.size(); ++i) {
      for (const auto& stretch : detail::violated_stretches(scenario, c, runs[i], dt)) {
        overlay.objects += fmt::format(
            "set object {} rect from first {:.10g}, graph 0 to first {:.10g}, graph 1 behind "
            "fc rgb {} fs transparent solid 0.15 noborder\n",
            ++object, stretch.t_start, stretch.t_end, quoted(colour(i)));
      }
    }
  }
  if (!any)
    return overlay;
  const fs::path file =
      path_inside(data, fmt::format("limits__{}__{}.csv", scenario.name, variable));
  write_file_atomically(file, limits);
  overlay.elements = fmt::format(
      "{} using \"t_start\":\"limit\":(column(\"t_end\") - column(\"t_start\")):(0) with "
      "vectors nohead dt 3 lw 1.5 lc rgb \"black\" title \"limit\"",
      quoted(file.string()));
  return overlay;
}

/// One panel: for every controller a min-max band and a median line of `column` from its band
/// file; optionally the setpoint from the first controller's file, and the constraints' overlay.
std::string panel(const std::vector<std::pair<std::string, fs::path>>& bands,
                  const std::string& column, const std::string& x, const std::string& label,
                  const std::string& setpoint_column, const Overlay& overlay = {}) {
  std::string s = overlay.objects + fmt::format("set ylabel {}\nplot ", quoted(label));
  std::string sep;
  for (std::size_t i = 0; i < bands.size(); ++i) {
    const std::string file = quoted(bands[i].second.string());
    s += sep + fmt::format(
                   "{} using {}:{}:{} with filledcurves fs transparent solid 0.2 noborder "
                   "lc rgb {} notitle",
                   file, quoted(x), quoted(column + "_min"), quoted(column + "_max"),
                   quoted(colour(i)));
    sep = ", ";
    s += sep + fmt::format("{} using {}:{} with lines lw 2 lc rgb {} title {}", file, quoted(x),
                           quoted(column + "_med"), quoted(colour(i)), quoted(bands[i].first));
  }
  if (!setpoint_column.empty() && !bands.empty()) {
    s += sep + fmt::format(
                   "{} using {}:{} with steps dt 2 lw 1.5 lc rgb \"black\" title "
                   "\"setpoint\"",
                   quoted(bands.front().second.string()), quoted("t_start"),
                   quoted(setpoint_column + "_med"));
  }
  if (!overlay.elements.empty())
    s += sep + overlay.elements;
  s += "\n";
  // Objects outlive the plot command: the next panel has its own.
  return overlay.objects.empty() ? s : s + "unset object\n";
}

std::string header() {
  return "set datafile separator \",\"\nset datafile columnheaders\nset grid\nset key outside "
         "right\n";
}

/// Draws `body` as PNG (`width` x `height`) and SVG, from one script.
bool draw(const fs::path& script_file, const std::string& body, const fs::path& stem, int width,
          int height, std::vector<fs::path>& written, std::string& problem) {
  const fs::path png = stem.string() + ".png";
  const fs::path svg = stem.string() + ".svg";
  std::string script = header();
  script += fmt::format("set terminal pngcairo noenhanced size {},{} font \",10\"\nset output {}\n",
                        width, height, quoted(png.string()));
  script += body + "set output\n";
  script += fmt::format("set terminal svg noenhanced size 1200,{} dynamic\nset output {}\n", 900,
                        quoted(svg.string()));
  script += body + "set output\n";
  if (!run_gnuplot(script_file, script, {png, svg}, true, problem))
    return false;
  written.push_back(png);
  written.push_back(svg);
  return true;
}

}  // namespace

std::vector<fs::path> write_plots(const Experiment& experiment, const StudyResult& result,
                                  const fs::path& out, std::string& problem) {
  std::vector<fs::path> written;
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) {
    problem = "gnuplot is not installed (Debian package gnuplot-nox); no plots were drawn";
    return written;
  }
  const fs::path plots = path_inside(out, "plots");
  const fs::path data = path_inside(plots, "data");
  create_folder(data);
  const Plant& plant = experiment.plant();
  const LoopSettings& loop = experiment.loop();
  const StudyPlan& plan = result.plan;
  const std::string time_label = quoted(time_column_name(plant.time_unit()));

  for (const auto& scenario : plan.test_scenarios) {
    const Scenario& limited = experiment.scenario(scenario);
    // A limited state gets a panel of its own when it is not a controlled one (a reactor
    // temperature under a concentration loop).
    std::vector<std::size_t> limited_states;
    for (const Constraint& c : limited.constraints) {
      if (c.kind == ConstrainedKind::state && c.limits_level() &&
          std::find(loop.controlled_states.begin(), loop.controlled_states.end(), c.index) ==
              loop.controlled_states.end() &&
          std::find(limited_states.begin(), limited_states.end(), c.index) ==
              limited_states.end()) {
        limited_states.push_back(c.index);
      }
    }
    std::vector<std::pair<std::string, fs::path>> bands;
    std::vector<std::vector<const Trajectory*>> band_runs;
    for (const auto& controller : plan.controllers) {
      const auto runs = rollouts(result, controller, scenario);
      if (runs.empty())
        continue;
      std::vector<std::string> columns;
      for (const auto& c : loop.controlled_names) {
        columns.push_back(c);
        columns.push_back(c + "_sp");
      }
      for (const std::size_t x : limited_states)
        columns.push_back(plant.states()[x].name);
      for (const auto& u : plant.inputs())
        columns.push_back(u.name);
      const fs::path file = path_inside(data, fmt::format("{}__{}.csv", controller, scenario));
      write_band(file, runs, columns, loop.dt);
      bands.emplace_back(controller, file);
      band_runs.push_back(runs);

      // The gains a controller scheduled, when it scheduled any (CIRL, gain tables).
      std::vector<std::string> gains;
      for (const auto& c : runs.front()->columns()) {
        if (c.rfind("kp_", 0) == 0 || c.rfind("tau_i_", 0) == 0 || c.rfind("tau_d_", 0) == 0) {
          gains.push_back(c);
        }
      }
      bool varies = false;
      for (const auto& g : gains) {
        const std::size_t col = runs.front()->column(g);
        for (std::size_t r = 1; r < runs.front()->rows() && !varies; ++r) {
          varies = runs.front()->at(r, col) != runs.front()->at(0, col);
        }
      }
      if (varies) {
        const fs::path gain_file =
            path_inside(data, fmt::format("gains__{}__{}.csv", controller, scenario));
        write_band(gain_file, runs, gains, loop.dt);
        const fs::path stem = path_inside(plots, fmt::format("gains_{}_{}", controller, scenario));
        std::string script =
            fmt::format("set multiplot layout {},1 title {}\nset xlabel {}\n", gains.size(),
                        quoted(fmt::format("PID gains of {} on {} ({})", controller, scenario,
                                           spread_title(runs.size()))),
                        time_label);
        for (const auto& g : gains) {
          script += panel({{controller, gain_file}}, g, "t_start", g, "");
        }
        script += "unset multiplot\n";
        if (!draw(path_inside(data, fmt::format("gains_{}_{}.gp", controller, scenario)), script,
                  stem, 1200, 250 * static_cast<int>(gains.size()), written, problem)) {
          return written;
        }
      }
    }
    if (bands.empty())
      continue;
    const std::size_t panels =
        loop.controlled_names.size() + limited_states.size() + plant.input_count();
    const fs::path stem = path_inside(plots, fmt::format("tracking_{}", scenario));
    std::string script;
    bool limits_drawn = false;
    const auto overlay = [&](ConstrainedKind kind, const std::string& name) {
      Overlay o = constraint_overlay(limited, kind, name, band_runs, loop.dt, data);
      limits_drawn = limits_drawn || !o.elements.empty();
      return o;
    };
    for (std::size_t j = 0; j < loop.controlled_names.size(); ++j) {
      const auto& name = loop.controlled_names[j];
      const auto& info = plant.states()[loop.controlled_states[j]];
      script += panel(bands, name, "t_end", fmt::format("{} [{}]", name, info.unit), name + "_sp",
                      overlay(ConstrainedKind::state, name));
    }
    for (const std::size_t x : limited_states) {
      const auto& info = plant.states()[x];
      script += panel(bands, info.name, "t_end", fmt::format("{} [{}]", info.name, info.unit), "",
                      overlay(ConstrainedKind::state, info.name));
    }
    for (const auto& u : plant.inputs()) {
      script += panel(bands, u.name, "t_start", fmt::format("{} [{}]", u.name, u.unit), "",
                      overlay(ConstrainedKind::input, u.name));
    }
    script = fmt::format("set multiplot layout {},1 title {}\nset xlabel {}\n", panels,
                         quoted(fmt::format("{}: {}{}", scenario, spread_title(plan.seeds),
                                            limits_drawn ? "; shaded: a limit violated" : "")),
                         time_label) +
             script + "unset multiplot\n";
    if (!draw(path_inside(data, fmt::format("tracking_{}.gp", scenario)), script, stem, 1200,
              260 * static_cast<int>(panels), written, problem)) {
      return written;
    }
  }

  // Over sampled plants, a box per controller of the costs of every rollout of every seed: the
  // spread the robustness table summarises, with its outliers.
  for (const auto& scenario : detail::sampled_test_scenarios(experiment, plan)) {
    const fs::path file = path_inside(data, fmt::format("costs__{}.csv", scenario));
    write_file_atomically(file, detail::cost_samples_csv(plan, result.evaluations, scenario));
    std::string tics;
    std::string boxes;
    for (std::size_t c = 0; c < plan.controllers.size(); ++c) {
      tics += fmt::format("{}{} {}", c == 0 ? "" : ", ", quoted(plan.controllers[c]), c + 1);
      boxes += fmt::format(
          "{}{} using ({}):(column(\"index\") == {} ? column(\"cost\") : NaN) lc rgb {} notitle",
          c == 0 ? "plot " : ", ", quoted(file.string()), c + 1, c + 1, quoted(colour(c)));
    }
    const std::string script = fmt::format(
        "set title {}\nset style data boxplot\nset style fill solid 0.25 border -1\n"
        "set style boxplot outliers pointtype 7\nset boxwidth 0.5\nset pointsize 0.5\n"
        "set xrange [0.5:{}.5]\nset xtics ({}) rotate by -20\nset ylabel {}\n{}\n",
        quoted(fmt::format("{}: cost per rollout over the sampled plants, every seed", scenario)),
        plan.controllers.size(), tics, quoted("total cost (minus the test reward)"), boxes);
    if (!draw(path_inside(data, fmt::format("robustness_{}.gp", scenario)), script,
              path_inside(plots, fmt::format("robustness_{}", scenario)), 1000, 600, written,
              problem)) {
      return written;
    }
  }

  // Learning curves: the best cost so far against evaluations, median and range over seeds.
  std::vector<std::pair<std::string, fs::path>> curves;
  for (const auto& controller : plan.controllers) {
    std::vector<const TrainingOutcome*> runs;
    for (const auto& p : result.policies) {
      if (p.controller == controller && p.trained && !p.training.curve.empty()) {
        runs.push_back(&p.training);
      }
    }
    if (runs.empty())
      continue;
    std::size_t batches = runs.front()->curve.size();
    for (const auto* r : runs)
      batches = std::min(batches, r->curve.size());
    std::string text = "evaluations,best_med,best_min,best_max\n";
    for (std::size_t b = 0; b < batches; ++b) {
      std::vector<double> best;
      for (const auto* r : runs)
        best.push_back(r->curve[b].best);
      const detail::Spread s = detail::spread_of(best);
      text += fmt::format("{},{:.10g},{:.10g},{:.10g}\n", runs.front()->curve[b].evaluations,
                          s.median, s.min, s.max);
    }
    const fs::path file = path_inside(data, fmt::format("learning__{}.csv", controller));
    write_file_atomically(file, text);
    curves.emplace_back(controller, file);
  }
  if (!curves.empty()) {
    const fs::path stem = path_inside(plots, "learning_curves");
    std::string script = "set xlabel \"evaluations\"\nset logscale y\n";
    script += panel(curves, "best", "evaluations", "best training cost", "");
    draw(path_inside(data, "learning_curves.gp"), script, stem, 1000, 600, written, problem);
  }
  return written;
}

std::vector<fs::path> write_rollout_plots(const Experiment& experiment,
                                          const std::string& controller,
                                          const std::string& scenario, const Trajectory& rollout,
                                          const fs::path& out, std::string& problem) {
  // A study of one policy on one scenario: the same figures as `run`, every band of zero width.
  StudyResult result;
  result.plan.controllers = {controller};
  result.plan.test_scenarios = {scenario};
  result.plan.seeds = 1;
  StudyEvaluation evaluation;
  evaluation.controller = controller;
  evaluation.scenario = scenario;
  evaluation.first_rollout = rollout;
  result.evaluations.push_back(std::move(evaluation));
  return write_plots(experiment, result, out, problem);
}

bool run_gnuplot(const fs::path& script_file, const std::string& script,
                 const std::vector<fs::path>& figures, bool keep_log, std::string& problem) {
  // The script kept is the one a user would run again; gnuplot runs a copy that draws each
  // figure under its temporary name.
  write_file_atomically(script_file, script);
  std::string drawing = script;
  for (const auto& figure : figures) {
    const std::string final_name = quoted(figure.string());
    const std::string temporary_name = quoted(temporary_sibling(figure).string());
    for (auto at = drawing.find(final_name); at != std::string::npos;
         at = drawing.find(final_name, at + temporary_name.size())) {
      drawing.replace(at, final_name.size(), temporary_name);
    }
  }
  const fs::path drawing_file = temporary_sibling(script_file);
  write_file_atomically(drawing_file, drawing);
  const fs::path log = script_file.string() + ".log";
  const fs::path log_temporary = temporary_sibling(log);
  const int status = std::system(fmt::format("gnuplot {} > {} 2>&1", quoted(drawing_file.string()),
                                             quoted(log_temporary.string()))
                                     .c_str());
  std::error_code ignored;
  fs::remove(drawing_file, ignored);
  if (status != 0) {
    for (const auto& figure : figures)
      fs::remove(temporary_sibling(figure), ignored);
    rename_into_place(log_temporary, log);
    problem = fmt::format("gnuplot failed on {} (see {})", script_file.string(), log.string());
    return false;
  }
  for (const auto& figure : figures)
    rename_into_place(temporary_sibling(figure), figure);
  if (keep_log)
    rename_into_place(log_temporary, log);
  else
    fs::remove(log_temporary, ignored);
  return true;
}

}  // namespace gs
