// A build without MPI: one process, rank 0 of 1, where every collective is local.

#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

#include "gainsched/engine/distributed/distributed.hpp"

namespace gs::distributed {

bool built_with_mpi() {
  return false;
}

Session::Session(int& /*argc*/, char**& /*argv*/) {}
Session::~Session() = default;

int rank() {
  return 0;
}
int size() {
  return 1;
}

int job_rank() {
  return 0;
}
int job_size() {
  return 1;
}

std::string describe_rank(int team_rank) {
  return fmt::format("rank {} of 1", team_rank);
}

Teams::Teams(int count) : count_(count), mine_(0) {
  if (count != 1)
    throw Error(fmt::format("cannot split 1 rank into {} teams", count));
}
Teams::~Teams() = default;

void send_to_job_root(const std::string& /*bytes*/) {
  throw Error("send_to_job_root called in a single process (rank 0 of the job)");
}
std::optional<Letter> poll_letter() {
  return std::nullopt;
}
Letter wait_for_letter() {
  throw Error("wait_for_letter in a single process: no one can write");
}
void wait_for_abort() {
  std::abort();  // a single process has no rank 0 but itself to wait for
}

void agree(const std::exception_ptr& local, const std::string& /*what*/) {
  if (local)
    std::rethrow_exception(local);
}

void broadcast(std::string& /*bytes*/) {}

std::vector<std::string> gather(const std::string& bytes) {
  return {bytes};
}

void abort_job(const std::string& message, int status) {
  std::fprintf(stderr, "%s\n", message.c_str());
  std::exit(status);
}

}  // namespace gs::distributed
