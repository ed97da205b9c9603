#pragma once
// GAINSCHED_UNDER_SANITIZER is 1 in a translation unit built with AddressSanitizer or
// ThreadSanitizer, 0 otherwise. gcc says so with __SANITIZE_ADDRESS__ / __SANITIZE_THREAD__,
// clang (14) only through __has_feature: tests that must behave differently under a sanitizer
// (its own malloc, its terabytes of reserved address space) ask this one macro.

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define GAINSCHED_UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define GAINSCHED_UNDER_SANITIZER 1
#endif
#endif

#ifndef GAINSCHED_UNDER_SANITIZER
#define GAINSCHED_UNDER_SANITIZER 0
#endif
