#pragma once
// What a long command says when it is stopped by a signal: where its progress is and how to go
// on. A launcher of a distributed run (mpirun) stops every rank with SIGTERM when one of them
// dies, so rank 0's notice is the run's own last word, after the launcher's.

#include <string>

namespace gs::cli {

/// From now until the process ends, SIGTERM, SIGINT and SIGHUP print "gainsched: stopped by
/// SIG...: " and `text` to stderr, then end the process as the signal would have. The text is
/// copied now (the handler only writes it), and is cut at 4 KiB.
void print_when_stopped(const std::string& text);

/// The signals' default actions again: the command has nothing left to lose.
void stop_printing_when_stopped();

}  // namespace gs::cli
