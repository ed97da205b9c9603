#pragma once
// Counts heap allocations made while a CountAllocations is alive, to check "never allocates".
//
// malloc itself is interposed (not operator new) because Eigen allocates through malloc. Include
// this header in exactly one source file of a test executable: it defines malloc, calloc and
// realloc, which forward to glibc's own.

#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* pointer, std::size_t size) noexcept;
}

namespace gs::testing {
// Not thread_local: the tests that count are single-threaded, and TLS access inside malloc is
// best avoided.
inline bool counting_allocations = false;
inline std::size_t allocations = 0;

class CountAllocations {
 public:
  CountAllocations() {
    allocations = 0;
    counting_allocations = true;
  }
  ~CountAllocations() { counting_allocations = false; }
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  std::size_t count() const { return allocations; }
};
}  // namespace gs::testing

extern "C" void* malloc(std::size_t size) noexcept {
  if (gs::testing::counting_allocations)
    ++gs::testing::allocations;
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) noexcept {
  if (gs::testing::counting_allocations)
    ++gs::testing::allocations;
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) noexcept {
  if (gs::testing::counting_allocations)
    ++gs::testing::allocations;
  return __libc_realloc(pointer, size);
}
