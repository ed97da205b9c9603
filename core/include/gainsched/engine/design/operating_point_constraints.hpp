#pragma once
// Whether a designed table's operating points respect the declared constraints
// (docs/constraints.md): a breakpoint whose steady state or input lies outside a level limit
// schedules gains for a point the plant may not be run at.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "gainsched/constraint.hpp"
#include "gainsched/engine/design/operating_points.hpp"
#include "gainsched/plant.hpp"

namespace gs::design {

/// One warning per found point of `points` and level limit of `constraints` (states and inputs;
/// an output has no steady value here) that the point's steady state or input violates:
/// "operating point x = 1.5: state 'x' = 1.5 is above its max 1.2 (loop.constraints)". The point
/// is named by `schedule_on` and its target `scheduled`.
std::vector<std::string> operating_point_violations(std::span<const Constraint> constraints,
                                                    const std::string& schedule_on,
                                                    std::size_t scheduled,
                                                    std::span<const OperatingPoint> points);

}  // namespace gs::design
