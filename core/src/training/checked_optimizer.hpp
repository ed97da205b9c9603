#pragma once
// The trainer's side of the optimizer contract (optimizer.hpp): every call into the plugin is
// marked for the crash report and has its exceptions reported with the plugin's name, and
// everything the plugin hands back is checked before the engine uses it. A violation is a
// PluginFailure naming the plugin and what it returned.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "gainsched/controller.hpp"
#include "gainsched/optimizer.hpp"
#include "gainsched/plugin_loader.hpp"

namespace gs::detail {

class CheckedOptimizer {
 public:
  /// `budget`: the evaluations the run may make (training.evaluations, or
  /// kMaxTrainingEvaluations when the optimizer sets it, `capped`).
  /// `starting_points` (SearchBox::starting_points) must lie in the box.
  CheckedOptimizer(PluginPtr<Optimizer> optimizer, const ParameterSpace& space, std::size_t budget,
                   bool capped, std::vector<Candidate> starting_points = {});

  void start(std::uint64_t seed);
  /// Continues from a checkpoint's state; throws ConfigError when the plugin refuses it.
  void load_state(const nlohmann::json& state);
  /// Throws what the plugin threw, unwrapped: the caller decides whether it is fatal.
  nlohmann::json save_state() const;

  bool finished() const;
  /// The next batch: not empty, within the budget left, each candidate of the box's size,
  /// finite and inside the box.
  std::vector<Candidate> ask();
  /// Hands the batch's costs back; the plugin's evaluations() must then count them.
  void tell(std::span<const Candidate> candidates, std::span<const double> costs);

  /// The best candidate (of the box's size, finite, inside the box) once something was told.
  Candidate best_candidate() const;
  double best_cost() const;
  /// The evaluations told, counted by the trainer.
  std::size_t evaluations() const { return evaluations_; }
  const std::string& name() const { return optimizer_.plugin_name(); }

 private:
  template <class Call>
  auto call(const char* what, Call&& call) const;
  void check_candidate(const Candidate& candidate, const char* source) const;

  PluginPtr<Optimizer> optimizer_;
  SearchBox box_;
  std::vector<std::string> names_;
  std::size_t budget_;
  bool capped_;
  std::size_t evaluations_ = 0;
};

}  // namespace gs::detail
