#include "gainsched/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {

namespace {

// ".<name>.tmp.<digits>": temporary_sibling()'s pattern, and nothing else.
bool is_temporary_name(const std::string& name) {
  const auto marker = name.rfind(".tmp.");
  if (name.size() < 2 || name[0] != '.' || marker == std::string::npos || marker < 2)
    return false;
  const std::string pid = name.substr(marker + 5);
  return !pid.empty() && pid.find_first_not_of("0123456789") == std::string::npos;
}

}  // namespace

std::filesystem::path temporary_sibling(const std::filesystem::path& file) {
  return file.parent_path() / fmt::format(".{}.tmp.{}", file.filename().string(), ::getpid());
}

void rename_into_place(const std::filesystem::path& temporary, const std::filesystem::path& file) {
  if (std::rename(temporary.c_str(), file.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw Error(fmt::format("cannot rename '{}' to '{}': {}", temporary.string(), file.string(),
                            std::strerror(error)));
  }
}

std::size_t remove_stale_temporaries(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  std::size_t removed = 0;
  std::error_code error;
  // Symbolic links are not followed: the folder's own files only.
  for (auto it = fs::recursive_directory_iterator(folder, error);
       !error && it != fs::recursive_directory_iterator(); it.increment(error)) {
    std::error_code kind_error;
    if (it->is_regular_file(kind_error) && is_temporary_name(it->path().filename().string())) {
      std::error_code unremovable;  // one that cannot go is harmless: it is hidden
      if (fs::remove(it->path(), unremovable))
        ++removed;
    }
  }
  return removed;
}

void write_file_atomically(const std::filesystem::path& file, std::string_view contents) {
  if (file.has_parent_path())
    std::filesystem::create_directories(file.parent_path());
  const std::filesystem::path temporary = temporary_sibling(file);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw Error(fmt::format("cannot write '{}': {}", temporary.string(), std::strerror(errno)));
  }
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      const int error = errno;
      ::close(fd);
      ::unlink(temporary.c_str());
      throw Error(fmt::format("cannot write '{}': {}", temporary.string(), std::strerror(error)));
    }
    written += static_cast<std::size_t>(n);
  }
  // fsync before rename: otherwise a crash can leave the new name pointing at an empty file.
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw Error(fmt::format("cannot write '{}': {}", temporary.string(), std::strerror(error)));
  }
  rename_into_place(temporary, file);
}

std::string read_file(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw ConfigError(fmt::format("cannot read '{}': {}", file.string(), std::strerror(errno)));
  }
  std::string contents;
  std::array<char, 65536> buffer;
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n == 0)
      break;
    if (n < 0) {
      if (errno == EINTR)
        continue;
      // A directory opens, and fails only here (EISDIR).
      const int error = errno;
      ::close(fd);
      throw ConfigError(fmt::format("cannot read '{}': {}", file.string(), std::strerror(error)));
    }
    contents.append(buffer.data(), static_cast<std::size_t>(n));
  }
  ::close(fd);
  return contents;
}

}  // namespace gs
