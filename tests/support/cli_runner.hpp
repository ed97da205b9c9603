#pragma once
// Running the gainsched CLI from a test, as a user would: a shell command run to its end with its
// output captured, or a child process the test waits on and kills (kill -9 then --resume).

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

namespace gs::testing {

struct CommandResult {
  int status = -1;     ///< the exit status; -1 when the command could not run or was killed
  std::string output;  ///< stdout and stderr
};

/// Runs `command` through the shell, stderr joined to stdout.
inline CommandResult run_shell(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe)
    return result;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe))
    result.output += buffer.data();
  const int status = ::pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// The whole of `file`; empty when there is none (a run that wrote nothing is for the test to
/// judge, and its log is read for failure messages).
inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A program started with fork/exec, its stdout and stderr going to a file. A child still
/// running when this goes out of scope (a failed ASSERT, say) is killed and reaped, so no test
/// leaves a process behind.
class ChildProcess {
 public:
  /// argv[0] is the program's path; throws std::system_error when fork() fails.
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& output) {
    // Everything is allocated before fork(): the child only calls async-signal-safe functions.
    std::vector<char*> args;
    for (const auto& a : argv)
      args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const std::string output_file = output.string();
    pid_ = ::fork();
    if (pid_ < 0)
      throw std::system_error(errno, std::generic_category(), "fork");
    if (pid_ == 0) {
      const int fd = ::open(output_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, STDOUT_FILENO);
        ::dup2(fd, STDERR_FILENO);
      }
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() {
    if (!reaped_) {
      ::kill(pid_, SIGKILL);
      reap(0);
    }
  }

  pid_t pid() const { return pid_; }

  /// Polls `condition` until it holds (true), or the child has exited or `timeout` has passed
  /// (false). The exit is looked at first: once the child has ended, the condition is not asked
  /// again (what a crashed run left behind must not pass for progress). wait() then returns the
  /// child's status.
  bool wait_until(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (reaped_ || reap(WNOHANG))
        return false;
      if (condition())
        return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  /// wait_until(`file` exists).
  bool wait_for_file(const std::filesystem::path& file, std::chrono::milliseconds timeout) {
    return wait_until([&] { return std::filesystem::exists(file); }, timeout);
  }

  /// SIGKILL, without warning, unless the child has been reaped (a zombie ignores it).
  void kill_hard() {
    if (!reaped_)
      ::kill(pid_, SIGKILL);
  }

  /// Waits for the child to end and returns its wait status (WIFSIGNALED, WEXITSTATUS, ...).
  int wait() {
    if (!reaped_ && !reap(0))
      throw std::system_error(errno, std::generic_category(), "waitpid");
    return status_;
  }

 private:
  // True when the child has been reaped (its status is in status_).
  bool reap(int options) {
    int status = 0;
    pid_t r;
    do {
      r = ::waitpid(pid_, &status, options);
    } while (r < 0 && errno == EINTR);
    if (r == pid_) {
      reaped_ = true;
      status_ = status;
    }
    return reaped_;
  }

  pid_t pid_ = -1;
  int status_ = 0;
  bool reaped_ = false;
};

}  // namespace gs::testing
