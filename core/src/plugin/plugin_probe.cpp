#include "plugin_probe.hpp"

#include <cxxabi.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "gainsched/crash_report.hpp"
#include "gainsched/plugin.hpp"

namespace gs::detail {

namespace {

// The child's answer: fields separated by '\0', the first "ok" or "error".
int g_answer_fd = -1;

void answer(std::initializer_list<std::string_view> fields) {
  std::string message;
  for (const auto field : fields) {
    message += field;
    message += '\0';
  }
  write_signal_safe(g_answer_fd, message);
}

std::string demangled(const char* name) {
  int status = 0;
  const std::unique_ptr<char, decltype(&std::free)> readable(
      abi::__cxa_demangle(name, nullptr, nullptr, &status), &std::free);
  return status == 0 && readable ? readable.get() : name;
}

[[noreturn]] void report_terminate() {
  answer({"error", fmt::format("a static initialiser threw {} while it was being loaded (a "
                               "plugin must not throw before its factory is called)",
                               escaping_exception())});
  ::_exit(0);
}

}  // namespace

std::string escaping_exception() {
  std::string what = "an exception";
  if (const std::type_info* type = abi::__cxa_current_exception_type())
    what = demangled(type->name());
  try {
    if (const auto error = std::current_exception())
      std::rethrow_exception(error);
  } catch (const std::exception& e) {
    what += fmt::format(" ({})", e.what());
  } catch (...) {
  }
  return what;
}

namespace {

[[noreturn]] void probe_in_child(const std::string& file) {
  for (const int signal_number : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT})
    ::signal(signal_number, SIG_DFL);
  // A static initialiser's exception either unwinds out of dlopen (caught here) or, where the
  // unwinder cannot pass the loader's frames, ends in std::terminate: both are reported alike.
  // glibc declares dlopen nothrow, so a try around a direct call may be compiled away (clang
  // does): the call goes through a pointer the compiler cannot see through.
  std::set_terminate(report_terminate);
  void* (*const volatile open_library)(const char*, int) = ::dlopen;
  void* handle = nullptr;
  try {
    handle = open_library(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  } catch (...) {
    report_terminate();
  }
  if (handle == nullptr) {
    const char* reason = ::dlerror();
    answer({"error", fmt::format("it cannot be loaded: {}", reason ? reason : "dlopen failed")});
    ::_exit(0);
  }
  using DescriptorFunction = const PluginDescriptor* (*)();
  const auto describe = reinterpret_cast<DescriptorFunction>(::dlsym(handle, kDescriptorSymbol));
  if (describe == nullptr) {
    answer({"error", fmt::format("it is not a gainsched plugin: it exports no '{}' (end the "
                                 "plugin's source with a GAINSCHED_EXPORT_... macro)",
                                 kDescriptorSymbol)});
    ::_exit(0);
  }
  const PluginDescriptor* descriptor = describe();
  if (descriptor == nullptr) {
    answer({"error", "it returned no plugin descriptor"});
    ::_exit(0);
  }
  // The ABI version is the descriptor's first field; the others are read at this ABI only.
  const std::string abi = std::to_string(descriptor->abi_version);
  if (descriptor->abi_version != kAbiVersion) {
    answer({"ok", abi});
    ::_exit(0);
  }
  const auto text = [](const char* s) { return s ? std::string_view(s) : std::string_view(); };
  answer({"ok", abi, std::to_string(static_cast<std::uint32_t>(descriptor->kind)),
          text(descriptor->name), text(descriptor->version), text(descriptor->summary)});
  ::_exit(0);
}

struct Pipe {
  int read = -1;
  int write = -1;
  Pipe() {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0)
      throw std::system_error(errno, std::generic_category(), "pipe2");
    read = fds[0];
    write = fds[1];
  }
  ~Pipe() {
    close_read();
    close_write();
  }
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;
  void close_read() {
    if (read >= 0)
      ::close(read);
    read = -1;
  }
  void close_write() {
    if (write >= 0)
      ::close(write);
    write = -1;
  }
};

// Reads both pipes to their end, or until the deadline; false when the deadline came first.
bool read_until_closed(Pipe& answer_pipe, Pipe& output_pipe, std::string& answer_text,
                       std::string& output_text) {
  const auto deadline = std::chrono::steady_clock::now() + kProbeTimeout;
  std::array<char, 4096> buffer{};
  while (answer_pipe.read >= 0 || output_pipe.read >= 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0)
      return false;
    std::array<pollfd, 2> fds{{{answer_pipe.read, POLLIN, 0}, {output_pipe.read, POLLIN, 0}}};
    const int ready = ::poll(fds.data(), fds.size(), static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR)
      continue;
    if (ready <= 0)
      return ready == 0 ? false : true;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0)
        continue;
      Pipe& pipe = i == 0 ? answer_pipe : output_pipe;
      std::string& text = i == 0 ? answer_text : output_text;
      const ssize_t n = ::read(pipe.read, buffer.data(), buffer.size());
      if (n > 0) {
        if (text.size() < 64 * 1024)
          text.append(buffer.data(), static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        pipe.close_read();
      }
    }
  }
  return true;
}

std::vector<std::string> split_fields(const std::string& text) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (std::size_t end = text.find('\0'); end != std::string::npos;
       start = end + 1, end = text.find('\0', start))
    fields.push_back(text.substr(start, end - start));
  return fields;
}

// What the child printed, on one line and short, to go with a crash.
std::string printed(const std::string& output) {
  std::string line;
  for (const char c : output) {
    if (c == '\n' || c == '\r' || c == '\t') {
      if (!line.empty() && line.back() != ' ')
        line += ' ';
    } else if (static_cast<unsigned char>(c) >= 0x20) {
      line += c;
    }
  }
  while (!line.empty() && line.back() == ' ')
    line.pop_back();
  if (line.size() > 300)
    line = line.substr(0, 300) + "...";
  return line.empty() ? "" : fmt::format("; it printed: {}", line);
}

}  // namespace

ProbedPlugin probe_plugin(const std::filesystem::path& file) {
  Pipe answer_pipe;
  Pipe output_pipe;
  const std::string path = file.string();
  const pid_t child = ::fork();
  if (child < 0)
    throw std::system_error(errno, std::generic_category(), "fork (to probe a plugin file)");
  if (child == 0) {
    g_answer_fd = answer_pipe.write;
    ::dup2(output_pipe.write, STDOUT_FILENO);
    ::dup2(output_pipe.write, STDERR_FILENO);
    probe_in_child(path);
  }
  answer_pipe.close_write();
  output_pipe.close_write();
  std::string answer_text;
  std::string output_text;
  const bool finished = read_until_closed(answer_pipe, output_pipe, answer_text, output_text);
  if (!finished)
    ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }

  ProbedPlugin probed;
  if (!finished) {
    probed.problem = fmt::format(
        "loading it did not finish within {} s (a static initialiser that never returns?)",
        kProbeTimeout.count());
    return probed;
  }
  const auto fields = split_fields(answer_text);
  if (WIFSIGNALED(status)) {
    probed.problem =
        fmt::format("loading it killed the probe process with signal {} ({}){}", WTERMSIG(status),
                    ::strsignal(WTERMSIG(status)), printed(output_text));
  } else if (fields.size() >= 2 && fields[0] == "error") {
    probed.problem = fields[1];
  } else if (fields.size() >= 2 && fields[0] == "ok") {
    probed.info.abi_version = static_cast<std::uint32_t>(std::stoul(fields[1]));
    if (fields.size() >= 6) {
      probed.info.kind = static_cast<PluginKind>(std::stoul(fields[2]));
      probed.info.name = fields[3];
      probed.info.version = fields[4];
      probed.info.summary = fields[5];
    }
    probed.info.file = file;
  } else {
    probed.problem =
        fmt::format("loading it ended the probe process with exit status {}{}",
                    WIFEXITED(status) ? WEXITSTATUS(status) : -1, printed(output_text));
  }
  return probed;
}

}  // namespace gs::detail
