// The MPI implementation of distributed.hpp: the only file of gainsched that includes mpi.h.
// Plain MPI C API, on a private duplicate of MPI_COMM_WORLD so that nothing else a plugin might
// send can be mistaken for ours. Only the main thread calls MPI (MPI_THREAD_FUNNELED).

#include <mpi.h>

#include <climits>
#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

#include "gainsched/engine/distributed/distributed.hpp"

namespace gs::distributed {

namespace {

// The job (a duplicate of MPI_COMM_WORLD) and the team in scope, which is the job outside a
// Teams scope. Teams are consecutive ranks, so a team rank is the job rank less the team's first.
MPI_Comm g_job = MPI_COMM_NULL;
int g_job_rank = 0;
int g_job_size = 1;
MPI_Comm g_comm = MPI_COMM_NULL;
int g_rank = 0;
int g_size = 1;
int g_team_first = 0;

// Tags: agree()'s failure message travels within a team, letters within the job; kNever is sent
// by no one, for a rank that waits to be aborted.
constexpr int kFailureTag = 1;
constexpr int kLetterTag = 2;
constexpr int kNeverTag = 3;

// Set by mpirun/mpiexec of Open MPI, MPICH and Intel MPI, and by srun --mpi=pmi2/pmix. A process
// started otherwise is a single process, and MPI_Init would cost it a second (Open MPI's
// singleton start-up) for nothing.
bool started_by_mpi_launcher() {
  for (const char* variable :
       {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"}) {
    if (std::getenv(variable) != nullptr)
      return true;
  }
  return false;
}

int checked_count(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(INT_MAX)) {
    abort_job(fmt::format("error: a message of {} bytes is too long for MPI", bytes), 1);
  }
  return static_cast<int>(bytes);
}

}  // namespace

bool built_with_mpi() {
  return true;
}

Session::Session(int& argc, char**& argv) {
  if (!started_by_mpi_launcher())
    return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  initialised_ = true;
  MPI_Comm_dup(MPI_COMM_WORLD, &g_job);
  MPI_Comm_rank(g_job, &g_job_rank);
  MPI_Comm_size(g_job, &g_job_size);
  g_comm = g_job;
  g_rank = g_job_rank;
  g_size = g_job_size;
  if (provided < MPI_THREAD_FUNNELED) {
    // Worker threads never call MPI, but they run while the main thread waits in it.
    abort_job("error: this MPI library does not support threads (MPI_THREAD_FUNNELED)", 1);
  }
}

Session::~Session() {
  if (!initialised_)
    return;
  MPI_Comm_free(&g_job);
  MPI_Finalize();
}

int rank() {
  return g_rank;
}
int size() {
  return g_size;
}
int job_rank() {
  return g_job_rank;
}
int job_size() {
  return g_job_size;
}

Teams::Teams(int count) : count_(count), mine_(0) {
  if (count < 1 || count > g_job_size) {
    throw Error(fmt::format("cannot split {} rank(s) into {} team(s)", g_job_size, count));
  }
  if (g_comm != g_job)
    throw Error("teams within teams are not supported");
  mine_ = team_of(g_job_rank, count, g_job_size);
  if (g_job == MPI_COMM_NULL)
    return;  // one process, not started by a launcher: the job is the team
  MPI_Comm team = MPI_COMM_NULL;
  MPI_Comm_split(g_job, mine_, g_job_rank, &team);
  g_comm = team;
  MPI_Comm_rank(g_comm, &g_rank);
  MPI_Comm_size(g_comm, &g_size);
  g_team_first = first_rank_of(mine_, count, g_job_size);
}

Teams::~Teams() {
  if (g_comm == g_job)
    return;
  MPI_Comm_free(&g_comm);
  g_comm = g_job;
  g_rank = g_job_rank;
  g_size = g_job_size;
  g_team_first = 0;
}

void send_to_job_root(const std::string& bytes) {
  if (g_job_rank == 0 || g_job == MPI_COMM_NULL)
    throw Error("send_to_job_root called on rank 0 of the job");
  // A blocking send: a non-blocking one whose rendezvous only this rank's next MPI call would
  // progress kept rank 0 waiting in its receive for this rank's whole next training.
  MPI_Send(bytes.data(), checked_count(bytes.size()), MPI_CHAR, 0, kLetterTag, g_job);
}

namespace {

Letter receive_letter(const MPI_Status& probed) {
  int length = 0;
  MPI_Get_count(&probed, MPI_CHAR, &length);
  Letter letter;
  letter.from = probed.MPI_SOURCE;
  letter.bytes.resize(static_cast<std::size_t>(length));
  MPI_Recv(letter.bytes.data(), length, MPI_CHAR, probed.MPI_SOURCE, kLetterTag, g_job,
           MPI_STATUS_IGNORE);
  return letter;
}

}  // namespace

std::optional<Letter> poll_letter() {
  if (g_job == MPI_COMM_NULL)
    return std::nullopt;
  int waiting = 0;
  MPI_Status probed;
  MPI_Iprobe(MPI_ANY_SOURCE, kLetterTag, g_job, &waiting, &probed);
  if (!waiting)
    return std::nullopt;
  return receive_letter(probed);
}

Letter wait_for_letter() {
  if (g_job == MPI_COMM_NULL || g_job_size == 1)
    throw Error("wait_for_letter in a job of one rank: no one can write");
  MPI_Status probed;
  MPI_Probe(MPI_ANY_SOURCE, kLetterTag, g_job, &probed);
  return receive_letter(probed);
}

void wait_for_abort() {
  if (g_job != MPI_COMM_NULL && g_job_size > 1) {
    char never = 0;
    MPI_Recv(&never, 1, MPI_CHAR, 0, kNeverTag, g_job, MPI_STATUS_IGNORE);
  }
  std::abort();  // rank 0 sent what it never sends, or there is no rank 0 to wait for
}

std::string describe_rank(int team_rank) {
  return fmt::format("rank {} of {}", g_team_first + team_rank, g_job_size);
}

void agree(const std::exception_ptr& local, const std::string& what) {
  if (g_size == 1) {
    if (local)
      std::rethrow_exception(local);
    return;
  }
  const int mine = local ? exit_status(local) : 0;
  std::vector<int> statuses(static_cast<std::size_t>(g_size));
  MPI_Allgather(&mine, 1, MPI_INT, statuses.data(), 1, MPI_INT, g_comm);
  int failed = -1;
  for (int r = 0; r < g_size && failed < 0; ++r) {
    if (statuses[static_cast<std::size_t>(r)] != 0)
      failed = r;
  }
  if (failed < 0)
    return;
  note_peers_informed();
  const int status = statuses[static_cast<std::size_t>(failed)];
  if (failed == 0) {
    if (g_rank == 0)
      std::rethrow_exception(local);
    throw PeerFailure(fmt::format("{} failed while {}", describe_rank(0), what), status);
  }
  // The lowest failing rank sends its message to rank 0, which prints it.
  constexpr int kTag = kFailureTag;
  if (g_rank == failed) {
    std::string message;
    try {
      std::rethrow_exception(local);
    } catch (const std::exception& e) {
      message = e.what();
    } catch (...) {
      message = "unknown error";
    }
    MPI_Send(message.data(), checked_count(message.size()), MPI_CHAR, 0, kTag, g_comm);
  } else if (g_rank == 0) {
    MPI_Status probe;
    MPI_Probe(failed, kTag, g_comm, &probe);
    int length = 0;
    MPI_Get_count(&probe, MPI_CHAR, &length);
    std::string message(static_cast<std::size_t>(length), '\0');
    MPI_Recv(message.data(), length, MPI_CHAR, failed, kTag, g_comm, MPI_STATUS_IGNORE);
    const std::string text =
        fmt::format("{} failed while {}: {}", describe_rank(failed), what, message);
    if (status == 2)
      throw ConfigError(text);
    throw Error(text);
  }
  throw PeerFailure(fmt::format("{} failed while {}", describe_rank(failed), what), status);
}

void broadcast(std::string& bytes) {
  if (g_size == 1)
    return;
  unsigned long long length = bytes.size();
  MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG_LONG, 0, g_comm);
  bytes.resize(static_cast<std::size_t>(length));
  MPI_Bcast(bytes.data(), checked_count(bytes.size()), MPI_CHAR, 0, g_comm);
}

std::vector<std::string> gather(const std::string& bytes) {
  if (g_size == 1)
    return {bytes};
  const int length = checked_count(bytes.size());
  std::vector<int> lengths(g_rank == 0 ? static_cast<std::size_t>(g_size) : 0);
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, g_comm);
  std::vector<int> offsets(lengths.size());
  std::size_t total = 0;
  for (std::size_t r = 0; r < lengths.size(); ++r) {
    offsets[r] = checked_count(total);
    total += static_cast<std::size_t>(lengths[r]);
  }
  std::string all(total, '\0');
  MPI_Gatherv(bytes.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR,
              0, g_comm);
  std::vector<std::string> parts;
  for (std::size_t r = 0; r < lengths.size(); ++r) {
    parts.push_back(
        all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(lengths[r])));
  }
  return parts;
}

void abort_job(const std::string& message, int status) {
  std::fprintf(stderr, "%s\n", message.c_str());
  std::fflush(stderr);
  if (g_job == MPI_COMM_NULL)
    std::exit(status);
  MPI_Abort(MPI_COMM_WORLD, status);
  std::exit(status);  // MPI_Abort does not return; this keeps [[noreturn]] honest
}

}  // namespace gs::distributed
