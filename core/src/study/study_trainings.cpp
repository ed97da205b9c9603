#include "study_trainings.hpp"

#include <algorithm>
#include <exception>
#include <filesystem>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "gainsched/engine/distributed/distributed.hpp"
#include "gainsched/engine/experiment/experiment.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/engine/training/fingerprint.hpp"
#include "gainsched/error.hpp"
#include "training_record.hpp"

namespace gs::detail {

namespace {

namespace fs = std::filesystem;

// What a team leader tells rank 0 of the job (a distributed::Letter holds one as JSON).
constexpr const char* kLogLetter = "log";
constexpr const char* kOutcomeLetter = "outcome";
constexpr const char* kFailureLetter = "failure";

// A failure another team reported, already saying which training and ranks it was.
class ReportedFailure : public Error {
 public:
  ReportedFailure(const std::string& message, int status) : Error(message), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

// "ranks 2-3" (or "rank 2") of the job: the team in scope.
std::string team_ranks() {
  const int first = distributed::job_rank() - distributed::rank();
  const int last = first + distributed::size() - 1;
  return first == last ? fmt::format("rank {}", first) : fmt::format("ranks {}-{}", first, last);
}

class StudyTrainer {
 public:
  StudyTrainer(const Experiment& experiment, const std::vector<StudyTraining>& trainings,
               const StudyRunOptions& options, std::vector<StudyPolicy>& policies)
      : experiment_(experiment), trainings_(trainings), options_(options), policies_(policies) {}

  void run() {
    const nlohmann::json left = distributed::collectively("reading the study's progress",
                                                          [&] { return find_trainings_left(); });
    std::string bytes = left.dump();
    distributed::broadcast(bytes);
    train_in_teams(nlohmann::json::parse(bytes));
    share_outcomes();
  }

 private:
  bool keeps_progress() const { return !options_.progress_dir.empty(); }
  fs::path record_of(const StudyTraining& t) const {
    return path_inside(options_.progress_dir,
                       fmt::format("{}-seed{}.json", t.controller, t.seed_index));
  }
  fs::path checkpoint_of(const StudyTraining& t) const {
    return path_inside(options_.progress_dir,
                       fmt::format("{}-seed{}.checkpoint.json", t.controller, t.seed_index));
  }

  // On rank 0 of the job, which alone is sure to see the progress folder (the others may run
  // on nodes that do not share it): the trainings not recorded yet, with their checkpoints.
  nlohmann::json find_trainings_left() {
    nlohmann::json left = nlohmann::json::array();
    if (!distributed::is_job_root())
      return left;
    for (std::size_t i = 0; i < trainings_.size(); ++i) {
      const StudyTraining& t = trainings_[i];
      const bool resuming = keeps_progress() && options_.resume;
      if (resuming && fs::exists(record_of(t))) {
        policies_[t.policy].training =
            read_training_record(record_of(t), experiment_.name(), t.controller, t.spec,
                                 experiment_fingerprint(experiment_, t.controller));
        options_.log(fmt::format("{}: seed {} ({}/{}) taken from {}: best cost {:.6g}",
                                 t.controller, t.spec.seed, t.seed_index + 1, t.seeds,
                                 record_of(t).string(), policies_[t.policy].training.best_cost));
        continue;
      }
      nlohmann::json entry{{"training", i}};
      if (resuming && fs::exists(checkpoint_of(t))) {
        const TrainingCheckpoint checkpoint = read_checkpoint(checkpoint_of(t));
        check_checkpoint_matches(checkpoint, experiment_.name(), t.controller, t.spec);
        require_checkpoint_fingerprint(checkpoint,
                                       experiment_fingerprint(experiment_, t.controller));
        entry["checkpoint"] = to_json(checkpoint);
      }
      left.push_back(std::move(entry));
    }
    return left;
  }

  void train_in_teams(const nlohmann::json& left) {
    if (left.empty())
      return;
    const int team_count =
        static_cast<int>(std::min<std::size_t>(left.size(), distributed::job_size()));
    std::optional<std::size_t> current;
    const distributed::Teams teams(team_count);
    try {
      for (std::size_t j = static_cast<std::size_t>(teams.mine()); j < left.size();
           j += static_cast<std::size_t>(team_count)) {
        current = left[j].at("training").get<std::size_t>();
        train_one(*current, left[j]);
      }
      current.reset();
      if (distributed::is_job_root()) {
        while (accepted_ < left.size())
          take(distributed::wait_for_letter());
      }
    } catch (...) {
      if (team_count == 1)
        throw;  // the job is one team: its collectives have told every rank already
      end_job(std::current_exception(), current);
    }
  }

  void train_one(std::size_t index, const nlohmann::json& entry) {
    const StudyTraining& t = trainings_[index];
    TrainingRunOptions run;
    run.threads = options_.threads;
    if (keeps_progress()) {
      run.checkpoint_file = checkpoint_of(t);
      if (entry.contains("checkpoint")) {
        run.resume_from = checkpoint_from_json(entry["checkpoint"], checkpoint_of(t).string());
        say(fmt::format("{}: seed {} continues from {} at batch {}", t.controller, t.spec.seed,
                        checkpoint_of(t).string(), run.resume_from->next_batch));
      }
      run.warning = [this](const std::string& message) { say("warning: " + message); };
    }
    if (distributed::is_job_root()) {
      // Between its own batches, rank 0 takes what the other teams have finished.
      run.progress = [this](const LearningCurvePoint&, std::size_t) {
        while (auto letter = distributed::poll_letter())
          take(*letter);
      };
    }
    TrainingOutcome outcome = train(experiment_, t.controller, t.spec, run);
    if (!distributed::is_root())
      return;  // the team's leader reports
    if (distributed::is_job_root()) {
      accept(index, std::move(outcome), team_ranks());
    } else {
      distributed::send_to_job_root(nlohmann::json{
          {"kind", kOutcomeLetter},
          {"training", index},
          {"ranks", team_ranks()},
          {"outcome", to_json(outcome)}}.dump());
    }
  }

  // A progress message of this team, printed by rank 0 of the job.
  void say(const std::string& text) {
    if (distributed::is_job_root())
      options_.log(text);
    else if (distributed::is_root())
      distributed::send_to_job_root(nlohmann::json{{"kind", kLogLetter}, {"text", text}}.dump());
  }

  // On rank 0 of the job: a letter of another team's leader.
  void take(const distributed::Letter& letter) {
    const nlohmann::json message = nlohmann::json::parse(letter.bytes);
    const std::string kind = message.at("kind").get<std::string>();
    if (kind == kLogLetter) {
      options_.log(message.at("text").get<std::string>());
    } else if (kind == kOutcomeLetter) {
      accept(message.at("training").get<std::size_t>(),
             training_outcome_from_json(message.at("outcome")),
             message.at("ranks").get<std::string>());
    } else if (kind == kFailureLetter) {
      throw ReportedFailure(message.at("text").get<std::string>(), message.at("status").get<int>());
    } else {
      throw Error(fmt::format("rank {} sent a letter of unknown kind '{}'", letter.from, kind));
    }
  }

  // On rank 0 of the job: a finished training, recorded at once.
  void accept(std::size_t index, TrainingOutcome outcome, const std::string& ranks) {
    const StudyTraining& t = trainings_[index];
    if (keeps_progress()) {
      write_training_record(record_of(t), experiment_.name(), t.controller, t.spec,
                            experiment_fingerprint(experiment_, t.controller), outcome);
      // The record now holds the training: its checkpoint is of no further use.
      std::error_code ignored;
      fs::remove(checkpoint_of(t), ignored);
    }
    options_.log(
        fmt::format(
            "{}: seed {} ({}/{}) trained with {}{}: best cost {:.6g} after {} evaluations in "
            "{:.1f} s{}",
            t.controller, t.spec.seed, t.seed_index + 1, t.seeds, t.spec.optimizer,
            distributed::job_size() > 1 ? " on " + ranks : std::string(), outcome.best_cost,
            outcome.evaluations, outcome.seconds,
            outcome.failures ? fmt::format(", {} failed evaluations", outcome.failures)
                             : std::string()) +
        (outcome.violating ? fmt::format("; {} of them violated a constraint, {} a hard one",
                                         outcome.violating->any, outcome.violating->hard)
                           : std::string()));
    policies_[t.policy].training = std::move(outcome);
    ++accepted_;
  }

  // A failure in a job of several teams, which cannot leave together through one collective:
  // rank 0 of the job prints it and ends every rank; a team leader tells rank 0 of its own; the
  // others wait, their leader having told them (PeerFailure) or being about to.
  [[noreturn]] void end_job(const std::exception_ptr& error,
                            const std::optional<std::size_t>& training) {
    int status = distributed::exit_status(error);
    std::string message;
    bool told_by_peer = false;
    bool names_its_training = false;
    try {
      std::rethrow_exception(error);
    } catch (const ReportedFailure& e) {
      message = e.what();
      status = e.status();
      names_its_training = true;
    } catch (const distributed::PeerFailure&) {
      told_by_peer = true;
    } catch (const std::exception& e) {
      message = e.what();
    } catch (...) {
      message = "unknown error";
    }
    if (training && !told_by_peer && !names_its_training) {
      const StudyTraining& t = trainings_[*training];
      message = fmt::format("training '{}' seed {} on {} failed: {}", t.controller, t.spec.seed,
                            team_ranks(), message);
    }
    if (distributed::is_job_root()) {
      distributed::abort_job(
          fmt::format("error: {}{}", message,
                      keeps_progress()
                          ? fmt::format("\nthe trainings finished so far are kept in {}",
                                        options_.progress_dir.string())
                          : std::string()),
          status);
    }
    if (!told_by_peer) {
      distributed::send_to_job_root(
          nlohmann::json{{"kind", kFailureLetter}, {"status", status}, {"text", message}}.dump());
    }
    distributed::wait_for_abort();
  }

  // Every rank evaluates a share of the policies: every rank needs every outcome.
  void share_outcomes() {
    if (distributed::job_size() == 1) {
      for (const auto& t : trainings_)
        policies_[t.policy].parameters = policies_[t.policy].training.best;
      return;
    }
    nlohmann::json outcomes = nlohmann::json::array();
    if (distributed::is_job_root()) {
      for (const auto& t : trainings_)
        outcomes.push_back(to_json(policies_[t.policy].training));
    }
    std::string bytes = outcomes.dump();
    distributed::broadcast(bytes);
    outcomes = nlohmann::json::parse(bytes);
    for (std::size_t i = 0; i < trainings_.size(); ++i) {
      StudyPolicy& policy = policies_[trainings_[i].policy];
      policy.training = training_outcome_from_json(outcomes.at(i));
      policy.parameters = policy.training.best;
    }
  }

  const Experiment& experiment_;
  const std::vector<StudyTraining>& trainings_;
  const StudyRunOptions& options_;
  std::vector<StudyPolicy>& policies_;
  std::size_t accepted_ = 0;
};

}  // namespace

void run_trainings(const Experiment& experiment, const std::vector<StudyTraining>& trainings,
                   const StudyRunOptions& options, std::vector<StudyPolicy>& policies) {
  StudyTrainer(experiment, trainings, options, policies).run();
}

}  // namespace gs::detail
