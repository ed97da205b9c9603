#pragma once
// Counts heap allocations made while a CountAllocations is alive, to check "never allocates".
//
// malloc itself is interposed (not operator new) because Eigen allocates through malloc. Include
// this header in exactly one source file of a test executable: it defines malloc, calloc and
// realloc, which forward to glibc's own.

#include <cstddef>

#include "gainsched/testing/sanitizer.hpp"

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

// Under AddressSanitizer or ThreadSanitizer, malloc is the sanitizer's: replacing it with
// glibc's would hand glibc blocks to the sanitizer's free (ASan aborts at the first allocation,
// before main: "CHECK failed: asan_posix.cpp ... tsd_key_inited"). Count through the sanitizer's
// allocation hook instead, which sees every malloc, calloc, realloc and operator new.
#if GAINSCHED_UNDER_SANITIZER
// From <sanitizer/allocator_interface.h>, which gcc does not ship; both runtimes export it.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace gs::testing::detail {
inline void count_allocation(const volatile void* /*pointer*/, std::size_t /*size*/) {
  if (counting_allocations)
    ++allocations;
}
inline void ignore_free(const volatile void* /*pointer*/) {}
inline const int hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(count_allocation, ignore_free);
}  // namespace gs::testing::detail
#else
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
#endif
