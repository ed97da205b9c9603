#include "output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>

#include <fmt/format.h>

#include "gainsched/engine/io/atomic_file.hpp"
#include "gainsched/engine/io/output_path.hpp"
#include "gainsched/error.hpp"
#include "stop_notice.hpp"

namespace gs::cli {

namespace fs = std::filesystem;

namespace {

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0)
    return "unknown-host";
  return name;
}

// The command line, as `ps` shows it.
std::string command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!text.empty() && text.back() == '\0')
    text.pop_back();
  for (char& c : text) {
    if (c == '\0' || c == '\n')
      c = ' ';
  }
  return text.empty() ? std::string("gainsched") : text;
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm parts{};
  ::gmtime_r(&now, &parts);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &parts);
  return text;
}

// What a lock file says: "key value" lines.
struct Holder {
  long pid = 0;
  std::string host;
  std::string command;
  std::string started;
};

Holder read_holder(const fs::path& lock) {
  Holder holder;
  std::ifstream in(lock);
  std::string line;
  while (std::getline(in, line)) {
    const auto space = line.find(' ');
    const std::string key = line.substr(0, space);
    const std::string value = space == std::string::npos ? "" : line.substr(space + 1);
    if (key == "pid")
      holder.pid = std::strtol(value.c_str(), nullptr, 10);
    else if (key == "host")
      holder.host = value;
    else if (key == "command")
      holder.command = value;
    else if (key == "started")
      holder.started = value;
  }
  return holder;
}

// Creates the lock, exclusively; false when it exists already.
bool create_lock(const fs::path& lock) {
  const int fd = ::open(lock.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (errno == EEXIST)
      return false;
    throw ConfigError(fmt::format("cannot claim the output folder '{}': cannot create '{}': {}",
                                  lock.parent_path().string(), lock.string(),
                                  std::strerror(errno)));
  }
  const std::string text = fmt::format("pid {}\nhost {}\ncommand {}\nstarted {}\n", ::getpid(),
                                       host_name(), command_line(), utc_now());
  const bool written = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  if (!written) {
    ::unlink(lock.c_str());
    throw ConfigError(fmt::format("cannot claim the output folder '{}': cannot write '{}'",
                                  lock.parent_path().string(), lock.string()));
  }
  return true;
}

bool runs_here(const Holder& holder) {
  if (holder.host != host_name())
    return true;  // another host's process cannot be checked: assume it runs
  if (holder.pid <= 0 || holder.pid == ::getpid())
    return false;  // a pid reused by this very process: the holder is gone
  if (::kill(static_cast<pid_t>(holder.pid), 0) != 0 && errno != EPERM)
    return false;
  // A process killed but not yet reaped (a zombie) still answers kill(pid, 0).
  std::ifstream stat(fmt::format("/proc/{}/stat", holder.pid));
  std::string pid, name, state;
  if (stat >> pid >> name >> state)
    return state != "Z" && state != "X";
  return true;
}

}  // namespace

OutputClaim::OutputClaim(const fs::path& out) {
  created_folder_ = create_folder(out);
  const fs::path lock = out / kLockName;
  // Twice at most: once more after taking over a stale lock.
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (create_lock(lock)) {
      lock_ = lock;
      remove_when_stopped(lock_);
      return;
    }
    const Holder holder = read_holder(lock);
    if (holder.host.empty() && holder.pid == 0 && attempt == 0) {
      // Being written this very moment by another process: give it the time to finish.
      ::usleep(100000);
      continue;
    }
    if (runs_here(holder)) {
      throw ConfigError(fmt::format(
          "the output folder '{}' is in use by pid {} on {} (started {}: {}); wait for it to "
          "finish or choose another --out (if that process is gone, remove {})",
          out.string(), holder.pid, holder.host.empty() ? "an unknown host" : holder.host,
          holder.started.empty() ? "at an unknown time" : holder.started, holder.command,
          lock.string()));
    }
    std::fprintf(stderr, "%s\n",
                 fmt::format("note: taking over {}: its holder, pid {} on this host ({}), no "
                             "longer runs",
                             lock.string(), holder.pid, holder.command)
                     .c_str());
    std::error_code ignored;
    fs::remove(lock, ignored);
  }
  throw ConfigError(
      fmt::format("cannot claim the output folder '{}': another process keeps "
                  "creating {}",
                  out.string(), lock.string()));
}

OutputClaim::~OutputClaim() {
  release();
}

OutputClaim::OutputClaim(OutputClaim&& other) noexcept
    : lock_(std::move(other.lock_)), created_folder_(other.created_folder_) {
  other.lock_.clear();
}

OutputClaim& OutputClaim::operator=(OutputClaim&& other) noexcept {
  if (this != &other) {
    release();
    lock_ = std::move(other.lock_);
    created_folder_ = other.created_folder_;
    other.lock_.clear();
  }
  return *this;
}

void OutputClaim::release() noexcept {
  if (lock_.empty())
    return;
  forget_removing_when_stopped();
  ::unlink(lock_.c_str());
  if (created_folder_) {
    std::error_code not_empty;  // a folder with anything in it stays
    fs::remove(lock_.parent_path(), not_empty);
  }
  lock_.clear();
}

OutputClaim prepare_output(const fs::path& out, std::initializer_list<const char*> outputs,
                           bool force) {
  OutputClaim claim(out);
  refuse_existing_outputs(out, outputs, force);
  return claim;
}

void refuse_existing_outputs(const fs::path& out, std::initializer_list<const char*> outputs,
                             bool force) {
  remove_stale_temporaries(out);
  // Before any work, not when the run ends: `--force` over a FIFO or a folder named summary.json
  // would otherwise be refused after minutes of work. An output without an extension (`plots`)
  // is a folder.
  for (const char* output : outputs) {
    check_write_target(out / output,
                       fs::path(output).has_extension() ? WriteTarget::file : WriteTarget::folder);
  }
  if (!force) {
    for (const char* output : outputs) {
      if (fs::exists(out / output)) {
        throw ConfigError(fmt::format(
            "'{}' already exists: choose another --out or pass --force to overwrite it (it is "
            "a result of an earlier command)",
            (out / output).string()));
      }
    }
  }
}

fs::path default_output_folder(const std::string& experiment, const std::string& leaf) {
  return path_inside("results", fs::path(experiment) / leaf);
}

void print_violations(const nlohmann::json& constraints) {
  for (const auto& c : constraints) {
    const std::string name =
        fmt::format("{} '{}'{}", c["kind"].get<std::string>(), c["variable"].get<std::string>(),
                    c["hard"].get<bool>() ? "" : " (soft)");
    for (const char* key : {"level", "rate"}) {
      if (!c.contains(key))
        continue;
      std::string limit;
      if (std::string(key) == "rate") {
        limit = fmt::format("max_rate {}", c["max_rate"].get<double>());
      } else {
        if (c.contains("min"))
          limit = fmt::format("min {}", c["min"].get<double>());
        if (c.contains("max"))
          limit += fmt::format("{}max {}", limit.empty() ? "" : ", ", c["max"].get<double>());
      }
      const nlohmann::json& m = c[key];
      const nlohmann::json& first = m["first_violation_time"]["worst"];
      std::printf(
          "%s\n",
          fmt::format(
              "constraint on {} ({}): {} of {} rollout(s) violated it; worst: {} "
              "steps, largest {:.6g}, integrated {:.6g}, first at {}",
              name, limit, c["rollouts_violated"].get<std::size_t>(),
              c["rollouts"].get<std::size_t>(), m["steps_violated"]["worst"].get<double>(),
              m["largest_violation"]["worst"].get<double>(),
              m["integrated_violation"]["worst"].get<double>(),
              first.is_null() ? std::string("none") : fmt::format("{:.6g}", first.get<double>()))
              .c_str());
    }
  }
}

}  // namespace gs::cli
