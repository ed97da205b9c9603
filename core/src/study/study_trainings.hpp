#pragma once
// The training half of a study: every (controller, seed) training, spread over the job. The
// trainings are independent, so the job is split into teams of consecutive ranks, as many as
// there are trainings left (up to one rank each); each team trains its share one after the other,
// its ranks splitting every batch (FitnessEvaluator). Rank 0 of the job trains with its own team
// and takes the others' outcomes as they come (distributed::Letter), writing each one's record
// at once, so a study killed at any point keeps every training finished by then.
//
// Which team trains what changes nothing: a training's result depends on its spec alone.

#include <cstddef>
#include <string>
#include <vector>

#include "gainsched/engine/study/study.hpp"
#include "gainsched/engine/training/training.hpp"

namespace gs::detail {

/// One training of a study.
struct StudyTraining {
  std::size_t policy = 0;  ///< its index in the study's policies
  std::string controller;
  std::size_t seed_index = 0;
  std::size_t seeds = 1;  ///< of this controller, for progress messages
  TrainingSpec spec;      ///< with the seed of seed_index
};

/// Trains each of `trainings` (taking those recorded in options.progress_dir when resuming) and
/// sets policies[t.policy].training and .parameters, on every rank. Collective over the job.
/// A training that fails on any rank ends the run: by an exception in a job of one team, and
/// otherwise by rank 0 printing the failure and ending the job (distributed::abort_job).
void run_trainings(const Experiment& experiment, const std::vector<StudyTraining>& trainings,
                   const StudyRunOptions& options, std::vector<StudyPolicy>& policies);

}  // namespace gs::detail
