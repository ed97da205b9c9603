#pragma once
// The solvers of a ShootingTranscription behind ShootingSolver; private to the core library.
// A backend owns what its solver carries from one solve to the next (options, a factorisation,
// a warm start), the transcription the problem.

#include <memory>
#include <span>

#include "gainsched/optimal_control/shooting_solver.hpp"

namespace gs::detail {

class ShootingTranscription;

class ShootingBackend {
 public:
  virtual ~ShootingBackend() = default;

  /// Solves the transcription from `plan` (its variable_count() values). `warm`: the plan is the
  /// last solution shifted, already nearly optimal. On SolveStatus::solved, `plan` becomes the
  /// solution and the multipliers (M x m each) those of its input bounds; otherwise all three
  /// keep their values. Never throws for a failed solve: the outcome says.
  virtual SolveOutcome solve(std::span<double> plan, std::span<double> input_lower_multipliers,
                             std::span<double> input_upper_multipliers, bool warm) = 0;
};

/// Ipopt (ipopt_shooting_backend.cpp, the only file that sees Ipopt), with the options that
/// `problem.settings()` choose; `problem` must outlive it.
std::unique_ptr<ShootingBackend> make_ipopt_shooting_backend(ShootingTranscription& problem);

}  // namespace gs::detail
