#include "constraint_overlay.hpp"

#include <algorithm>

namespace gs::detail {

namespace {

/// The limit of `constraint` in force in `sub` (the loop's in a scenario that writes none).
const Constraint& in_force(const Scenario& scenario, const SubEpisode& sub,
                           std::size_t constraint) {
  return sub.constraints.empty() ? scenario.constraints[constraint] : sub.constraints[constraint];
}

double row_time(std::size_t row, double dt) {
  // write_band()'s clock, so that the overlay lines up with the curves.
  return static_cast<double>(row) * dt;
}

}  // namespace

std::vector<LimitSegment> limit_segments(const Scenario& scenario, std::size_t constraint,
                                         double dt) {
  std::vector<LimitSegment> segments;
  std::size_t first_row = 0;
  for (const SubEpisode& sub : scenario.sub_episodes) {
    const Constraint& limit = in_force(scenario, sub, constraint);
    const double start = row_time(first_row, dt);
    const double end = row_time(first_row + sub.steps, dt);
    for (const auto& side : {limit.min, limit.max}) {
      if (side)
        segments.push_back({start, end, *side});
    }
    first_row += sub.steps;
  }
  return segments;
}

std::vector<ViolatedStretch> violated_stretches(const Scenario& scenario, std::size_t constraint,
                                                std::span<const Trajectory* const> runs,
                                                double dt) {
  std::vector<ViolatedStretch> stretches;
  const Constraint& declared = scenario.constraints[constraint];
  if (declared.kind == ConstrainedKind::output || runs.empty())
    return stretches;
  const bool state = declared.kind == ConstrainedKind::state;
  std::vector<std::size_t> columns;
  std::size_t rows = runs.front()->rows();
  for (const Trajectory* run : runs) {
    columns.push_back(run->column(declared.name));
    rows = std::min(rows, run->rows());
  }
  std::size_t first_row = 0;
  for (const SubEpisode& sub : scenario.sub_episodes) {
    const Constraint& limit = in_force(scenario, sub, constraint);
    bool open = false;
    for (std::size_t k = 0; k < sub.steps; ++k) {
      const std::size_t row = first_row + k;
      // The row a sample is recorded in: a state's x_k is the state after step k - 1.
      const bool recorded = state ? (k == 0 || row - 1 < rows) : row < rows;
      bool violated = false;
      for (std::size_t r = 0; r < runs.size() && recorded && !violated; ++r) {
        const double value =
            state ? (k == 0 ? sub.initial_state[declared.index] : runs[r]->at(row - 1, columns[r]))
                  : runs[r]->at(row, columns[r]);
        violated = limit.violation(value) > 0.0;
      }
      if (violated && open) {
        stretches.back().t_end = row_time(row + 1, dt);
      } else if (violated) {
        stretches.push_back({row_time(row, dt), row_time(row + 1, dt)});
      }
      open = violated;
    }
    first_row += sub.steps;
  }
  return stretches;
}

}  // namespace gs::detail
