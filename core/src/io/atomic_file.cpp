#include "gainsched/engine/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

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

/// "a character device", ...: what a name that is neither a regular file nor a folder is.
std::string kind_of(mode_t mode) {
  if (S_ISCHR(mode))
    return "a character device";
  if (S_ISBLK(mode))
    return "a block device";
  if (S_ISFIFO(mode))
    return "a FIFO (named pipe)";
  if (S_ISSOCK(mode))
    return "a socket";
  if (S_ISDIR(mode))
    return "a folder";
  if (S_ISLNK(mode))
    return "a symbolic link";
  if (S_ISREG(mode))
    return "a regular file";
  return "neither a regular file nor a folder";
}

[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& what,
                         WriteTarget expected) {
  throw ConfigError(fmt::format(
      "cannot write '{}': it is {}, not {} (a writer replaces only a regular file and writes only "
      "into a folder; choose another name or remove it)",
      path.string(), what, expected == WriteTarget::file ? "a regular file" : "a folder"));
}

}  // namespace

void check_write_target(const std::filesystem::path& path, WriteTarget expected) {
  struct stat seen {};
  if (::lstat(path.c_str(), &seen) != 0) {
    const int error = errno;
    if (error == ENOENT)
      return;  // a new name
    if (error == ENOTDIR)
      return;  // a parent is not a folder: create_folder() names it
    throw ConfigError(fmt::format("cannot write '{}': {}", path.string(), std::strerror(error)));
  }
  if (S_ISLNK(seen.st_mode)) {
    std::error_code error;
    const auto target = std::filesystem::read_symlink(path, error);
    struct stat named {};
    const bool resolves = ::stat(path.c_str(), &named) == 0;
    if (expected == WriteTarget::folder && resolves && S_ISDIR(named.st_mode))
      return;  // a link to a folder is that folder
    const std::string to = error ? std::string("?") : target.string();
    refuse(path,
           resolves ? fmt::format("a symbolic link (to '{}', {})", to, kind_of(named.st_mode))
                    : fmt::format("a symbolic link (to '{}', which does not exist)", to),
           expected);
  }
  if (expected == WriteTarget::file ? S_ISREG(seen.st_mode) : S_ISDIR(seen.st_mode))
    return;
  refuse(path, kind_of(seen.st_mode), expected);
}

bool create_folder(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  if (folder.empty())
    return false;
  // The folder, or its nearest existing parent, must be a folder (create_directories would
  // otherwise fail with a bare "File exists" or "Not a directory").
  for (fs::path at = folder; !at.empty(); at = at.parent_path()) {
    struct stat seen {};
    if (::lstat(at.c_str(), &seen) == 0) {
      check_write_target(at, WriteTarget::folder);
      break;
    }
    if (at == at.parent_path())
      break;
  }
  std::error_code error;
  const bool created = fs::create_directories(folder, error);
  if (error) {
    throw ConfigError(
        fmt::format("cannot create the folder '{}': {}", folder.string(), error.message()));
  }
  return created;
}

std::filesystem::path temporary_sibling(const std::filesystem::path& file) {
  return file.parent_path() / fmt::format(".{}.tmp.{}", file.filename().string(), ::getpid());
}

void rename_into_place(const std::filesystem::path& temporary, const std::filesystem::path& file) {
  try {
    check_write_target(file, WriteTarget::file);
  } catch (...) {
    ::unlink(temporary.c_str());
    throw;
  }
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
  // Before anything is created: a refused target leaves no folder and no temporary behind.
  check_write_target(file, WriteTarget::file);
  if (file.has_parent_path())
    create_folder(file.parent_path());
  const std::filesystem::path temporary = temporary_sibling(file);
  // Not through a symbolic link, and never blocked by a FIFO of the temporary's name.
  const int fd = ::open(temporary.c_str(),
                        O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
  if (fd < 0) {
    throw Error(fmt::format("cannot write '{}': {}", temporary.string(), std::strerror(errno)));
  }
  struct stat opened {};
  if (::fstat(fd, &opened) != 0 || !S_ISREG(opened.st_mode)) {
    ::close(fd);
    refuse(temporary, kind_of(opened.st_mode), WriteTarget::file);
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
