#include "gainsched/engine/io/regular_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {

namespace {

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() {
    if (fd_ >= 0)
      ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

std::string read_regular_file(const std::filesystem::path& file, std::string_view what,
                              std::uintmax_t limit, std::string_view limit_name,
                              std::string_view folder_hint) {
  const auto refuse = [&](std::string_view reason) {
    throw ConfigError(fmt::format("cannot read {} '{}': {}", what, file.string(), reason));
  };
  const auto too_large = [&](std::uintmax_t size) {
    throw ConfigError(fmt::format("{} '{}' is {} bytes, more than the limit of {} bytes ({})", what,
                                  file.string(), size, limit, limit_name));
  };
  std::error_code error;
  // stat(), not open(): opening a FIFO blocks until a writer comes.
  const auto status = std::filesystem::status(file, error);
  // The error_code forms: a name too long for the file system is a reason, not a crash.
  if (error && error != std::errc::no_such_file_or_directory)
    refuse(error.message());
  if (!std::filesystem::exists(status))
    refuse("no such file");
  if (std::filesystem::is_directory(status)) {
    refuse(folder_hint.empty() ? std::string("it is a folder")
                               : fmt::format("it is a folder; {}", folder_hint));
  }
  if (!std::filesystem::is_regular_file(status))
    refuse("not a regular file");
  const auto size = std::filesystem::file_size(file, error);
  if (!error && size > limit)
    too_large(size);
  // O_NONBLOCK: should the name have become a FIFO since the stat(), open() does not wait.
  const FileDescriptor fd(::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0)
    refuse(std::strerror(errno));
  struct stat opened {};
  if (::fstat(fd.get(), &opened) != 0)
    refuse(std::strerror(errno));
  if (!S_ISREG(opened.st_mode))
    refuse("not a regular file");
  const auto opened_size = static_cast<std::uintmax_t>(opened.st_size);
  if (opened_size > limit)
    too_large(opened_size);
  std::string text(static_cast<std::size_t>(opened_size), '\0');
  std::size_t used = 0;
  for (;;) {
    if (used == text.size()) {
      // Read one byte past the size seen: a file that grew is refused, not read without end.
      if (text.size() > limit)
        too_large(text.size());
      text.resize(
          std::min<std::uintmax_t>(limit + 1, std::max<std::size_t>(2 * text.size(), 4096)));
    }
    const ssize_t got = ::read(fd.get(), text.data() + used, text.size() - used);
    if (got < 0) {
      if (errno == EINTR)
        continue;
      refuse(std::strerror(errno));
    }
    if (got == 0)
      break;
    used += static_cast<std::size_t>(got);
  }
  if (used > limit)
    too_large(used);
  text.resize(used);
  return text;
}

}  // namespace gs
