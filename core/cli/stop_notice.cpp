#include "stop_notice.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "gainsched/crash_report.hpp"

namespace gs::cli {

namespace {

// The handler may run at any point of the program: it reads only this buffer, filled before it
// is installed, and calls only async-signal-safe functions (write, signal, raise).
std::array<char, 4096> g_text{};
std::size_t g_length = 0;

void write_all(const char* bytes, std::size_t length) {
  write_signal_safe(STDERR_FILENO, {bytes, length});
}

extern "C" void on_stop(int signal_number) {
  const char* name = signal_number == SIGTERM  ? "SIGTERM"
                     : signal_number == SIGINT ? "SIGINT"
                                               : "SIGHUP";
  write_all("\ngainsched: stopped by ", 23);
  write_all(name, std::strlen(name));
  write_all(": ", 2);
  write_all(g_text.data(), g_length);
  write_all("\n", 1);
  // The default action, once this handler returns: the exit status says which signal it was.
  ::signal(signal_number, SIG_DFL);
  ::raise(signal_number);
}

}  // namespace

void print_when_stopped(const std::string& text) {
  g_length = std::min(text.size(), g_text.size());
  std::memcpy(g_text.data(), text.data(), g_length);
  struct sigaction action {};
  action.sa_handler = on_stop;
  sigemptyset(&action.sa_mask);
  for (const int signal_number : {SIGTERM, SIGINT, SIGHUP})
    ::sigaction(signal_number, &action, nullptr);
}

void stop_printing_when_stopped() {
  for (const int signal_number : {SIGTERM, SIGINT, SIGHUP})
    ::signal(signal_number, SIG_DFL);
}

}  // namespace gs::cli
