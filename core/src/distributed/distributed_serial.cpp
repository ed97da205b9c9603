// A build without MPI: one process, rank 0 of 1, where every collective is local.

#include <cstdio>
#include <cstdlib>

#include "distributed/distributed.hpp"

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
