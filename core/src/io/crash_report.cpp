#include "gainsched/crash_report.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

#include "gainsched/temporary_folders.hpp"

namespace gs {

namespace {

struct CallMark {
  const PluginSite* site = nullptr;
  const char* call = nullptr;
  const EpisodePosition* position = nullptr;
};

// initial-exec: libgainsched is linked, not dlopen()ed, so its TLS is in the static block and
// reading it from a signal handler never goes through a lazy (allocating) __tls_get_addr.
thread_local CallMark t_mark __attribute__((tls_model("initial-exec")));

constexpr int kCrashSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};

const char* signal_name(int signal_number) {
  switch (signal_number) {
    case SIGSEGV:
      return "SIGSEGV (invalid memory access)";
    case SIGBUS:
      return "SIGBUS (bus error)";
    case SIGFPE:
      return "SIGFPE (arithmetic fault)";
    case SIGILL:
      return "SIGILL (illegal instruction)";
    case SIGABRT:
      return "SIGABRT (abort)";
    default:
      return "a fatal signal";
  }
}

// A fixed buffer filled with async-signal-safe operations only.
class ReportBuffer {
 public:
  void add(std::string_view text) {
    const std::size_t n = std::min(text.size(), text_.size() - length_);
    std::memcpy(text_.data() + length_, text.data(), n);
    length_ += n;
  }
  void add(const char* text) { add(std::string_view(text, std::strlen(text))); }
  void add(std::size_t value) {
    char digits[24];
    std::size_t n = 0;
    do {
      digits[n++] = static_cast<char>('0' + value % 10);
      value /= 10;
    } while (value > 0);
    while (n > 0 && length_ < text_.size())
      text_[length_++] = digits[--n];
  }
  void write_to_stderr() const { write_signal_safe(STDERR_FILENO, {text_.data(), length_}); }

 private:
  std::array<char, 2048> text_{};
  std::size_t length_ = 0;
};

void describe_mark(const CallMark& mark, ReportBuffer& report) {
  report.add(mark.site->description());
  if (mark.call) {
    report.add(", in ");
    report.add(mark.call);
  }
  if (mark.position) {
    report.add(", scenario '");
    report.add(mark.position->scenario);
    report.add("', sub-episode ");
    report.add(mark.position->sub_episode);
    report.add(", step ");
    report.add(mark.position->step);
  }
}

extern "C" void on_crash(int signal_number) {
  // SA_RESETHAND has restored the default action; the signal is blocked until this returns, so
  // raise() delivers it (with its default action and exit status) right after.
  ReportBuffer report;
  report.add("\ngainsched: ");
  report.add(signal_name(signal_number));
  const CallMark mark = t_mark;
  if (mark.site) {
    report.add(" inside ");
    describe_mark(mark, report);
    report.add("\ngainsched: the plugin ended the process; fix or remove it\n");
  } else {
    report.add(
        " outside every plugin call: a fault of gainsched itself; please report it with the "
        "command that caused it\n");
  }
  report.write_to_stderr();
  // What a plugin unpacked (an FMU's folder) goes with the process; async-signal-safe too.
  temporary_folders::remove_all();
  ::raise(signal_number);
}

std::array<char, 64 * 1024> g_alternate_stack{};

}  // namespace

void write_signal_safe(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t written = ::write(fd, bytes.data(), bytes.size());
    if (written <= 0)
      return;
    bytes.remove_prefix(static_cast<std::size_t>(written));
  }
}

PluginSite::PluginSite(std::string_view label, std::string_view file) {
  append(label);
  label_length_ = length_;
  if (!file.empty()) {
    append(" (");
    append(file);
    append(")");
  }
}

void PluginSite::append(std::string_view text) {
  const std::size_t n = std::min(text.size(), text_.size() - length_);
  std::memcpy(text_.data() + length_, text.data(), n);
  length_ += n;
}

PluginCallScope::PluginCallScope(const PluginSite& site, const char* call,
                                 const EpisodePosition* position) noexcept
    : site_(t_mark.site), call_(t_mark.call), position_(t_mark.position) {
  t_mark = CallMark{&site, call, position};
}

PluginCallScope::~PluginCallScope() {
  t_mark = CallMark{site_, call_, position_};
}

std::string_view current_plugin_call() {
  return t_mark.site ? t_mark.site->description() : std::string_view();
}

void install_crash_report() {
  static bool installed = false;
  if (installed)
    return;
  installed = true;
  stack_t stack{};
  stack.ss_sp = g_alternate_stack.data();
  stack.ss_size = g_alternate_stack.size();
  const bool has_stack = ::sigaltstack(&stack, nullptr) == 0;
  struct sigaction action {};
  action.sa_handler = on_crash;
  action.sa_flags = SA_RESETHAND | (has_stack ? SA_ONSTACK : 0);
  sigemptyset(&action.sa_mask);
  for (const int signal_number : kCrashSignals)
    ::sigaction(signal_number, &action, nullptr);
}

}  // namespace gs
