#include "gainsched/temporary_folders.hpp"

#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>

namespace gs::temporary_folders {
namespace {

// A slot is free, being written or cleared (by add/forget, on some thread), or holding a path.
enum State : int { kFree, kBusy, kHeld };

struct Slot {
  std::atomic<int> state{kFree};
  pid_t owner = 0;
  std::array<char, kPathBytes> path{};
};

std::array<Slot, kCapacity> g_slots;

static_assert(std::atomic<int>::is_always_lock_free, "a signal handler reads the slots' state");

// The records of getdents64(2) (glibc declares no wrapper before 2.30, and readdir allocates).
struct LinuxDirent64 {
  std::uint64_t d_ino;
  std::int64_t d_off;
  unsigned short d_reclen;
  unsigned char d_type;
  char d_name[1];
};

bool is_dot(const char* name) {
  return name[0] == '.' && (name[1] == '\0' || (name[1] == '.' && name[2] == '\0'));
}

// Removes the contents of the open folder `fd` (symbolic links are removed, never followed).
// Entries are removed while the folder is read, so it is read again until a pass finds nothing.
void remove_contents(int fd, int depth) {
  alignas(8) char buffer[1024];
  for (int pass = 0; pass < 1000; ++pass) {
    bool found = false;
    ::lseek(fd, 0, SEEK_SET);
    for (;;) {
      const long bytes = ::syscall(SYS_getdents64, fd, buffer, sizeof buffer);
      if (bytes <= 0)
        break;
      for (long at = 0; at < bytes;) {
        const auto* entry = reinterpret_cast<const LinuxDirent64*>(buffer + at);
        at += entry->d_reclen;
        if (is_dot(entry->d_name))
          continue;
        found = true;
        if (::unlinkat(fd, entry->d_name, 0) == 0)
          continue;
        // A folder (unlinkat without AT_REMOVEDIR fails with EISDIR): empty it, then remove it.
        if (depth < kMaxDepth) {
          const int child =
              ::openat(fd, entry->d_name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
          if (child >= 0) {
            remove_contents(child, depth + 1);
            ::close(child);
          }
        }
        ::unlinkat(fd, entry->d_name, AT_REMOVEDIR);
      }
    }
    if (!found)
      return;
  }
}

void remove_folder(const char* path) {
  const int fd = ::open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd >= 0) {
    remove_contents(fd, 0);
    ::close(fd);
  }
  ::rmdir(path);
}

}  // namespace

bool add(const std::filesystem::path& folder) noexcept {
  const std::string& text = folder.native();
  if (text.empty() || text.size() >= kPathBytes)
    return false;
  for (Slot& slot : g_slots) {
    int expected = kFree;
    if (!slot.state.compare_exchange_strong(expected, kBusy))
      continue;
    std::memcpy(slot.path.data(), text.c_str(), text.size() + 1);
    slot.owner = ::getpid();
    slot.state.store(kHeld);
    return true;
  }
  return false;
}

void forget(const std::filesystem::path& folder) noexcept {
  for (Slot& slot : g_slots) {
    int expected = kHeld;
    if (!slot.state.compare_exchange_strong(expected, kBusy))
      continue;
    const bool same = std::strcmp(slot.path.data(), folder.c_str()) == 0;
    if (same)
      slot.path[0] = '\0';
    slot.state.store(same ? kFree : kHeld);
    if (same)
      return;
  }
}

std::size_t registered() noexcept {
  std::size_t count = 0;
  for (const Slot& slot : g_slots)
    count += slot.state.load() == kHeld ? 1 : 0;
  return count;
}

void remove_all() noexcept {
  const pid_t me = ::getpid();
  for (Slot& slot : g_slots) {
    int expected = kHeld;
    if (!slot.state.compare_exchange_strong(expected, kBusy))
      continue;
    if (slot.owner == me)
      remove_folder(slot.path.data());
    slot.path[0] = '\0';
    slot.state.store(kFree);
  }
}

}  // namespace gs::temporary_folders
