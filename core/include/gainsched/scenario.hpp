#pragma once
// Scenarios: what a closed loop is run through. A scenario is one or more sub-episodes run one
// after the other, each from a fresh reset; its cost is the sum of theirs.

#include <cstddef>
#include <string>
#include <vector>

#include "gainsched/schedule.hpp"

namespace gs {

struct SubEpisode {
  std::size_t steps = 0;
  std::vector<StepSchedule> setpoints;     ///< one per controlled variable
  std::vector<StepSchedule> disturbances;  ///< one per plant disturbance
  std::vector<double> initial_state;       ///< one per plant state
};

struct Scenario {
  std::string name;
  std::vector<SubEpisode> sub_episodes;
  std::size_t total_steps() const;
};

}  // namespace gs
