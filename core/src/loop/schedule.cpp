#include "gainsched/schedule.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "gainsched/config.hpp"
#include "gainsched/error.hpp"

namespace gs {

StepSchedule::StepSchedule(double value) : start_steps_{0}, values_{value} {}

StepSchedule::StepSchedule(std::vector<std::size_t> start_steps, std::vector<double> values)
    : start_steps_(std::move(start_steps)), values_(std::move(values)) {
  if (start_steps_.empty() || start_steps_.size() != values_.size()) {
    throw Error("a schedule needs as many start steps as values, and at least one");
  }
  if (start_steps_.front() != 0)
    throw Error("a schedule must start at step 0");
  if (!std::is_sorted(start_steps_.begin(), start_steps_.end(),
                      [](std::size_t a, std::size_t b) { return a <= b; })) {
    throw Error("a schedule's start steps must increase strictly");
  }
}

double StepSchedule::at(std::size_t step) const {
  // Schedules have a handful of changes: a linear scan beats a binary search here.
  std::size_t i = 0;
  while (i + 1 < start_steps_.size() && start_steps_[i + 1] <= step)
    ++i;
  return values_[i];
}

StepSchedule parse_schedule(const ConfigNode& node, std::size_t horizon) {
  if (node.is_scalar())
    return StepSchedule(node.as_double());
  if (!node.is_map()) {
    node.fail_expected(
        "a number, {blocks: [...], block_steps: n} or {steps: [...], values: [...]}");
  }
  std::vector<std::size_t> starts;
  std::vector<double> values;
  if (node.has("blocks")) {
    node.allow_only({"blocks", "block_steps"});
    const ConfigNode blocks = node["blocks"];
    values = blocks.as_doubles();
    if (values.empty())
      blocks.fail("a schedule needs at least one block");
    const ConfigNode length = node["block_steps"];
    const std::size_t n = length.as_size();
    if (n == 0)
      length.fail("expected a positive number of steps per block, found 0");
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i > 0 && i * n >= horizon) {
        blocks.fail(
            fmt::format("block {} would start at step {}, beyond the {} steps of the episode", i,
                        i * n, horizon));
      }
      starts.push_back(i * n);
    }
  } else if (node.has("steps") || node.has("values")) {
    node.allow_only({"steps", "values"});
    const ConfigNode steps = node["steps"];
    const ConfigNode value_node = node["values"];
    values = value_node.as_doubles();
    for (std::size_t i = 0; i < steps.size(); ++i)
      starts.push_back(steps.at(i).as_size());
    if (starts.size() != values.size()) {
      node.fail(
          fmt::format("'steps' has {} entries but 'values' has {}: expected one value per step",
                      starts.size(), values.size()));
    }
    if (starts.empty())
      steps.fail("a schedule needs at least one step");
    if (starts.front() != 0)
      steps.at(0).fail("the first change must be at step 0");
    for (std::size_t i = 1; i < starts.size(); ++i) {
      if (starts[i] <= starts[i - 1]) {
        steps.at(i).fail(fmt::format("steps must increase strictly: step {} follows step {}",
                                     starts[i], starts[i - 1]));
      }
      if (starts[i] >= horizon) {
        steps.at(i).fail(
            fmt::format("step {} is beyond the {} steps of the episode", starts[i], horizon));
      }
    }
  } else {
    node.fail("a schedule mapping needs 'blocks' and 'block_steps', or 'steps' and 'values'");
  }
  return StepSchedule(std::move(starts), std::move(values));
}

}  // namespace gs
