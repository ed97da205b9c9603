#pragma once
// A DesignRequest for the design tests.

#include <string>
#include <utility>
#include <vector>

#include "gainsched/engine/design/gain_schedule_design.hpp"

namespace gs::design {

/// The request of `controller`'s loops scheduled on `schedule_on` over `grid` (built from
/// std::string arguments: assigning literals to its strings trips GCC 12's -Wrestrict at -O3).
inline DesignRequest make_request(const std::string& controller, const std::string& schedule_on,
                                  std::vector<double> grid) {
  DesignRequest r;
  r.controller = controller;
  r.schedule_on = schedule_on;
  r.grid = std::move(grid);
  r.table_name = controller + "_table";
  return r;
}

}  // namespace gs::design
