#include "gainsched/engine/design/operating_point_constraints.hpp"

#include <fmt/format.h>

namespace gs::design {

std::vector<std::string> operating_point_violations(std::span<const Constraint> constraints,
                                                    const std::string& schedule_on,
                                                    std::size_t scheduled,
                                                    std::span<const OperatingPoint> points) {
  std::vector<std::string> warnings;
  for (const OperatingPoint& point : points) {
    if (!point.found())
      continue;
    for (const Constraint& c : constraints) {
      if (c.kind == ConstrainedKind::output || !c.limits_level())
        continue;
      const double value =
          c.kind == ConstrainedKind::state ? point.state[c.index] : point.inputs[c.index];
      if (!(c.violation(value) > 0.0))
        continue;
      const bool below = c.min && value < *c.min;
      warnings.push_back(
          fmt::format("operating point {} = {:g}: {} = {:.6g} is {} its {} {:g} (loop.constraints)",
                      schedule_on, point.targets[scheduled], c.describe(), value,
                      below ? "below" : "above", below ? "min" : "max", below ? *c.min : *c.max));
    }
  }
  return warnings;
}

}  // namespace gs::design
