#pragma once
/// @file
/// Counting allocators for the allocation-freedom tests of the real-time code
/// (docs/architecture.md, Conventions). Replaces the global operator new/delete with counting
/// versions and, except under AddressSanitizer, interposes malloc itself through glibc's __libc_*
/// entry points, because Eigen's dynamic-size storage calls malloc directly and would bypass a
/// counting operator new. ASan owns malloc, so under -DSAMFOV_SANITIZE=ON only operator new is
/// counted (kCountsMalloc is then false).
///
/// The replacement functions are definitions: include this header in exactly ONE translation
/// unit of a test binary (a second one would not link), and give that test its own binary so
/// that the replacements do not leak into others.

#include <atomic>
#include <cstdlib>
#include <new>

namespace samfov::test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kCountsMalloc = false;
#else
inline constexpr bool kCountsMalloc = true;
#endif

inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_new_calls{0};
inline std::atomic<long> g_malloc_calls{0};

/// Calls made while a counting window was open.
struct AllocationCounts {
  long new_calls = 0;     // operator new / new[] (all overloads)
  long malloc_calls = 0;  // malloc, calloc, realloc, aligned_alloc, memalign, posix_memalign
                          // (operator new goes through malloc, so it counts here too); 0 if
                          // !kCountsMalloc
  long total() const { return new_calls + malloc_calls; }
};

/// Counts the allocations made while `fn` runs (not thread-safe with other counting windows).
template <typename Fn>
AllocationCounts allocationsDuring(Fn&& fn) {
  g_new_calls = 0;
  g_malloc_calls = 0;
  g_counting = true;
  fn();
  g_counting = false;
  AllocationCounts counts;
  counts.new_calls = g_new_calls.load();
  counts.malloc_calls = g_malloc_calls.load();
  return counts;
}

namespace counting_allocator_detail {
[[maybe_unused]] inline void countMalloc() {
  if (g_counting.load(std::memory_order_relaxed)) g_malloc_calls.fetch_add(1);
}
inline void countNew() {
  if (g_counting.load(std::memory_order_relaxed)) g_new_calls.fetch_add(1);
}
inline void* countedNew(std::size_t size) {
  countNew();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace counting_allocator_detail

}  // namespace samfov::test

#if !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  samfov::test::counting_allocator_detail::countMalloc();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  samfov::test::counting_allocator_detail::countMalloc();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  samfov::test::counting_allocator_detail::countMalloc();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  samfov::test::counting_allocator_detail::countMalloc();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  samfov::test::counting_allocator_detail::countMalloc();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  samfov::test::counting_allocator_detail::countMalloc();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}
#endif

void* operator new(std::size_t size) {
  return samfov::test::counting_allocator_detail::countedNew(size);
}
void* operator new[](std::size_t size) {
  return samfov::test::counting_allocator_detail::countedNew(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  samfov::test::counting_allocator_detail::countNew();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  samfov::test::counting_allocator_detail::countNew();
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
