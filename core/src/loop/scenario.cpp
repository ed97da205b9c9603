#include "gainsched/scenario.hpp"

namespace gs {

std::size_t Scenario::total_steps() const {
  std::size_t steps = 0;
  for (const auto& sub : sub_episodes)
    steps += sub.steps;
  return steps;
}

}  // namespace gs
