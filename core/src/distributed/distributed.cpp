// What a distributed run shares with a single process, whichever implementation is built.

#include "gainsched/engine/distributed/distributed.hpp"

namespace gs::distributed {

namespace {
bool g_peers_informed = false;
}  // namespace

void note_peers_informed() {
  g_peers_informed = true;
}
bool peers_informed() {
  return g_peers_informed;
}

PeerFailure::PeerFailure(const std::string& message, int status)
    : Error(message), status_(status) {}
PeerFailure::~PeerFailure() = default;

int Teams::first_rank_of(int team, int count, int job_size) {
  return static_cast<int>(static_cast<long long>(team) * job_size / count);
}

int Teams::team_of(int job_rank, int count, int job_size) {
  int team = count - 1;
  while (team > 0 && first_rank_of(team, count, job_size) > job_rank)
    --team;
  return team;
}

int exit_status(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const PeerFailure& e) {
    return e.status();
  } catch (const ConfigError&) {
    return 2;
  } catch (...) {
    return 1;
  }
}

}  // namespace gs::distributed
