// `loop.setpoint_lag`: how many steps late the controller is shown the setpoint, one lag or one
// per age of its setpoint history (LoopSettings::shown_setpoint_lag).

#include <fmt/format.h>

#include "experiment_sections.hpp"
#include "gainsched/limits.hpp"

namespace gs::detail {

namespace {

std::size_t read_lag(const ConfigNode& entry) {
  const std::size_t steps = entry.as_size();
  if (steps > limits::history_steps) {
    entry.fail(
        fmt::format("a lag of {} steps is more than the limit of {} "
                    "(limits::history_steps)",
                    steps, limits::history_steps));
  }
  return steps;
}

}  // namespace

void read_loop_setpoint_lags(const ConfigNode& section, const Plant& /*plant*/,
                             LoopSettings& loop) {
  const auto lag = section.find("setpoint_lag");
  if (!lag)
    return;
  if (lag->is_sequence()) {
    if (lag->size() > limits::history_steps)
      lag->fail(fmt::format("more than {} lags (limits::history_steps)", limits::history_steps));
    for (std::size_t i = 0; i < lag->size(); ++i)
      loop.setpoint_lags.push_back(read_lag(lag->at(i)));
    if (loop.setpoint_lags.empty())
      lag->fail("expected at least one lag");
  } else {
    // Older ages continue one step further each (LoopSettings::shown_setpoint_lag).
    loop.setpoint_lags.push_back(read_lag(*lag));
  }
}

}  // namespace gs::detail
