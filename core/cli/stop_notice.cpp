#include "stop_notice.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "gainsched/crash_report.hpp"
#include "gainsched/temporary_folders.hpp"

namespace gs::cli {

namespace {

// The handler may run at any point of the program: it reads only these buffers, filled before
// it is installed, and calls only async-signal-safe functions (write, access, unlink, signal,
// raise, memcpy, strlen, and temporary_folders::remove_all's openat, getdents64, unlinkat,
// close).
std::array<char, 4096> g_text{};
std::size_t g_length = 0;
std::array<char, 4096> g_unless_exists{};  // the notice is for when this file exists
std::array<char, 4096> g_otherwise{};      // ... and this one for when it does not
std::size_t g_otherwise_length = 0;
std::array<char, 4096> g_claim{};  // the output folder's lock file, removed on the way out

// The notice is assembled here and written with one write(): a reader of the pipe gets it whole.
// Written in pieces, mpirun forwarded the first piece of rank 0's notice and, busy ending the
// job after a rank was killed, none of the rest (DistributedTest.AStudyWhoseRankIsKilled...).
std::array<char, 4096 + 64> g_notice{};

class NoticeWriter {
 public:
  void add(const char* bytes, std::size_t length) {
    const std::size_t room = g_notice.size() - length_;
    const std::size_t taken = length < room ? length : room;
    std::memcpy(g_notice.data() + length_, bytes, taken);
    length_ += taken;
  }
  void add(const char* text) { add(text, std::strlen(text)); }
  void write() const { write_signal_safe(STDERR_FILENO, {g_notice.data(), length_}); }

 private:
  std::size_t length_ = 0;
};

// Copies `text` into `buffer`, NUL-terminated, cut to fit; returns its length.
template <std::size_t N>
std::size_t keep(std::array<char, N>& buffer, const std::string& text) {
  const std::size_t length = std::min(text.size(), N - 1);
  std::memcpy(buffer.data(), text.data(), length);
  buffer[length] = '\0';
  return length;
}

extern "C" void on_stop(int signal_number) {
  if (g_length > 0) {
    const char* name = signal_number == SIGTERM  ? "SIGTERM"
                       : signal_number == SIGINT ? "SIGINT"
                                                 : "SIGHUP";
    const bool first_text =
        g_unless_exists[0] == '\0' || ::access(g_unless_exists.data(), F_OK) == 0;
    NoticeWriter notice;
    notice.add("\ngainsched: stopped by ");
    notice.add(name);
    notice.add(": ");
    if (first_text)
      notice.add(g_text.data(), g_length);
    else
      notice.add(g_otherwise.data(), g_otherwise_length);
    notice.add("\n");
    notice.write();
  }
  if (g_claim[0] != '\0')
    ::unlink(g_claim.data());
  temporary_folders::remove_all();  // an FMU's unpack folder, say
  // The default action, once this handler returns: the exit status says which signal it was.
  ::signal(signal_number, SIG_DFL);
  ::raise(signal_number);
}

void install() {
  struct sigaction action {};
  action.sa_handler = on_stop;
  sigemptyset(&action.sa_mask);
  for (const int signal_number : {SIGTERM, SIGINT, SIGHUP})
    ::sigaction(signal_number, &action, nullptr);
}

}  // namespace

void print_when_stopped(const std::string& text) {
  g_unless_exists[0] = '\0';
  g_length = keep(g_text, text);
  install();
}

void print_when_stopped(const std::string& text, const std::filesystem::path& file,
                        const std::string& text_without_file) {
  g_length = 0;  // not printed half-set
  keep(g_unless_exists, file.string());
  g_otherwise_length = keep(g_otherwise, text_without_file);
  g_length = keep(g_text, text);
  install();
}

// The handler stays installed: with nothing to print or release it only removes the registered
// temporary folders before the signal's default action.
void stop_printing_when_stopped() {
  g_length = 0;
}

void remove_when_stopped(const std::filesystem::path& file) {
  keep(g_claim, file.string());
  install();
}

void forget_removing_when_stopped() {
  g_claim[0] = '\0';
}

void remove_temporary_folders_when_stopped() {
  install();
}

}  // namespace gs::cli
