#pragma once
// The processes of a distributed run (MPI ranks) and the few collective operations gainsched
// needs. This header names no MPI type: MPI is confined to distributed_mpi.cpp, and a build
// without MPI (distributed_serial.cpp) is one process of rank 0, where every operation is local.
//
// The model is SPMD: every rank runs the same command on the same experiment. Two places hand
// work to other ranks: the FitnessEvaluator (the members of a batch, over the ranks of a team) and
// the study runner (whole trainings, one team each, and the evaluation rollouts). Everything else
// runs everywhere, with rank 0 of the job alone writing files and printing.
//
// A team is a set of consecutive ranks that trains together. Outside a Teams scope the whole job
// is one team; inside one, rank(), size() and the collectives below act within this process's
// team, so a training runs the same code whether it has the job or a part of it.
//
// MPI is initialised only when the process was started by an MPI launcher (mpirun, mpiexec,
// srun): run on its own, an MPI build behaves exactly like a build without MPI and pays no
// MPI start-up.

#include <cstddef>
#include <exception>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "gainsched/error.hpp"

namespace gs::distributed {

/// Whether this gainsched was built with MPI (GAINSCHED_MPI=ON).
bool built_with_mpi();

/// Joins the job for the lifetime of the object when the process was started by an MPI
/// launcher (MPI_Init_thread, MPI_THREAD_FUNNELED: only the main thread communicates), and
/// leaves it (MPI_Finalize) on destruction. One per process, made in main().
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

 private:
  // Unused by the serial build (distributed_serial.cpp), which has nothing to leave.
  [[maybe_unused]] bool initialised_ = false;
};

/// This process's rank in its team and the size of the team; 0 and 1 outside a distributed run.
int rank();
int size();
inline bool is_root() {
  return rank() == 0;
}

/// Items [first, last) of `count` that part `part` of `parts` takes: contiguous slices, as even
/// as can be (7 over 3: 2, 2, 3). How batches and evaluations are split over ranks.
inline std::pair<std::size_t, std::size_t> slice(std::size_t count, int part, int parts) {
  const auto p = static_cast<std::size_t>(part);
  const auto n = static_cast<std::size_t>(parts);
  return {count * p / n, count * (p + 1) / n};
}

/// This process's rank in the job and the number of ranks of the job, whatever team is in scope.
int job_rank();
int job_size();
inline bool is_job_root() {
  return job_rank() == 0;
}

/// "rank 4 of 6": rank `team_rank` of this process's team as the job numbers it, for messages.
std::string describe_rank(int team_rank);

/// Splits the job into `count` teams of consecutive ranks, as even as can be, for the lifetime of
/// the object. Collective over the whole job; `count` in [1, job_size()]. Not nested.
class Teams {
 public:
  explicit Teams(int count);
  ~Teams();
  Teams(const Teams&) = delete;
  Teams& operator=(const Teams&) = delete;

  int count() const { return count_; }
  /// This process's team, in [0, count()).
  int mine() const { return mine_; }
  /// The team of rank `job_rank` when the job is split into `count`; its first rank leads it.
  static int team_of(int job_rank, int count, int job_size);
  static int first_rank_of(int team, int count, int job_size);

 private:
  int count_;
  int mine_;
};

/// Letters to rank 0 of the job, outside every collective and whatever team either is in: how
/// the teams of a study report what they finished while rank 0 trains too. Letters from one rank
/// arrive in the order they were sent.
struct Letter {
  int from = 0;  ///< the sender's rank in the job
  std::string bytes;
};
/// On a rank other than 0 of the job: sends `bytes`, returning once rank 0 has taken them (it
/// takes letters between its own batches, so the wait is at most one of its batches).
void send_to_job_root(const std::string& bytes);
/// On rank 0 of the job: a letter that has arrived, if any.
std::optional<Letter> poll_letter();
/// On rank 0 of the job: the next letter, waiting for it.
Letter wait_for_letter();

/// For a rank whose failure rank 0 of the job has been told of: waits for rank 0 to end the job
/// (abort_job), which it does once it has printed the failure.
[[noreturn]] void wait_for_abort();

/// Thrown on the ranks other than the one that failed, once every rank knows of the failure:
/// the failing rank's message is printed by rank 0, so these exit quietly with `status()`.
class PeerFailure : public Error {
 public:
  PeerFailure(const std::string& message, int status);
  ~PeerFailure() override;
  int status() const { return status_; }

 private:
  int status_;
};

/// The exit status the CLI gives an error: 2 for bad input (ConfigError), 1 otherwise.
int exit_status(const std::exception_ptr& error);

/// Collective: every rank says whether its part of a step (`what`, e.g. "loading the
/// experiment") failed. If none did, returns. Otherwise throws on every rank, so that all leave
/// together and none waits for the others: on rank 0 an error of the same status whose message
/// names the rank that failed (the lowest, with its message), elsewhere a PeerFailure.
void agree(const std::exception_ptr& local, const std::string& what);

/// Runs `step`, then agree()s on its outcome: the wrapper for work before a collective that can
/// fail on some ranks only (a file missing or a plugin that does not load on one node).
template <class Step>
auto collectively(const std::string& what, Step&& step) -> decltype(step()) {
  std::exception_ptr error;
  if constexpr (std::is_void_v<decltype(step())>) {
    try {
      step();
    } catch (...) {
      error = std::current_exception();
    }
    agree(error, what);
  } else {
    decltype(step()) result{};
    try {
      result = step();
    } catch (...) {
      error = std::current_exception();
    }
    agree(error, what);
    return result;
  }
}

/// Records that every other rank knows the run is ending with an error (agree() failed, or
/// rank 0 told them): main() can then return its status instead of aborting the job.
void note_peers_informed();
bool peers_informed();

/// Collective: rank 0's `bytes` replace every other rank's.
void broadcast(std::string& bytes);

/// Collective: on rank 0, every rank's `bytes` in rank order; elsewhere, an empty vector.
std::vector<std::string> gather(const std::string& bytes);

/// Ends every rank of the job now, with `status`, after printing `message` to stderr. For an
/// error after which the other ranks may be waiting in a collective this rank will never reach.
[[noreturn]] void abort_job(const std::string& message, int status);

}  // namespace gs::distributed
