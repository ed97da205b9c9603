#pragma once
// The crash report: when a plugin ends the process (abort(), a null dereference, a division by
// zero...), the CLI's handlers for SIGSEGV, SIGBUS, SIGFPE, SIGILL and SIGABRT write which plugin
// the engine was inside before the default action ends the process with that signal:
//
//   gainsched: SIGSEGV inside plant plugin 'segv' (/path/gainsched-plant-segv.so), in
//   derivatives(), scenario 's1', sub-episode 0, step 2
//
// A handler may run at any instruction, so everything it reads is prepared beforehand: each
// plugin has a PluginSite (its description, formatted once when it is opened), and the engine
// marks the calls it makes into a plugin with a PluginCallScope, which only stores pointers in a
// thread_local record. Nothing is allocated, locked or formatted per call.

#include <array>
#include <cstddef>
#include <string_view>

namespace gs {

/// A plugin as messages and the crash report name it, formatted once: the label
/// "<kind> plugin '<name>'" and the description "<label> (<file>)".
class PluginSite {
 public:
  /// An empty `file` leaves the description equal to the label. A very long path is cut to the
  /// capacity, never overrun.
  PluginSite(std::string_view label, std::string_view file);
  std::string_view label() const { return {text_.data(), label_length_}; }
  std::string_view description() const { return {text_.data(), length_}; }

 private:
  void append(std::string_view text);

  std::array<char, 1024> text_{};
  std::size_t label_length_ = 0;
  std::size_t length_ = 0;
};

/// Where in an episode the engine is, for the report; the closed loop updates `step` in place.
struct EpisodePosition {
  std::string_view scenario;
  std::size_t sub_episode = 0;
  std::size_t step = 0;
};

/// Marks the current thread as inside `call` (a string literal, e.g. "derivatives()") of `site`,
/// at `position` when given, until the scope ends; scopes nest (the previous mark is restored).
class PluginCallScope {
 public:
  PluginCallScope(const PluginSite& site, const char* call,
                  const EpisodePosition* position = nullptr) noexcept;
  ~PluginCallScope();
  PluginCallScope(const PluginCallScope&) = delete;
  PluginCallScope& operator=(const PluginCallScope&) = delete;

 private:
  const PluginSite* site_;
  const char* call_;
  const EpisodePosition* position_;
};

/// The description of what the current thread is inside ("" outside every plugin call), for
/// tests and messages.
std::string_view current_plugin_call();

/// Writes all of `bytes` to `fd` with write(2), retrying short writes; gives up on an error.
/// Async-signal-safe, for signal handlers and forked children.
void write_signal_safe(int fd, std::string_view bytes);

/// Installs the handlers (once; later calls do nothing). A handler writes the report with
/// write(2) only, then restores the default action and re-raises, so the exit status is the
/// signal's. The main thread gets an alternate signal stack, so a plugin's stack overflow is
/// reported too.
void install_crash_report();

}  // namespace gs
