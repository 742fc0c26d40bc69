#include "heap_counter.hpp"

#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {

std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
thread_local bool t_tracing = false;
constexpr int kTraceDepth = 24;  // frames printed per allocation with SAFEWALK_ALLOC_TRACE

bool trace_requested() {
  static const bool requested = [] {
    const char* v = std::getenv("SAFEWALK_ALLOC_TRACE");
    return v != nullptr && v[0] == '1';
  }();
  return requested;
}

[[gnu::noinline]] void trace_allocation() {
  t_tracing = true;  // backtrace may allocate: not counted, not traced
  void* frames[kTraceDepth];
  const int depth = backtrace(frames, kTraceDepth);
  backtrace_symbols_fd(frames, depth, STDERR_FILENO);
  (void)!write(STDERR_FILENO, "--\n", 3);
  t_tracing = false;
}

void count_allocation() {
  if (!g_counting.load(std::memory_order_relaxed) || t_tracing) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (trace_requested()) trace_allocation();
}

}  // namespace

extern "C" {
void* __real_malloc(std::size_t n);
void* __real_calloc(std::size_t count, std::size_t n);
void* __real_realloc(void* p, std::size_t n);
void* __wrap_malloc(std::size_t n) {
  count_allocation();
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t count, std::size_t n) {
  count_allocation();
  return __real_calloc(count, n);
}
void* __wrap_realloc(void* p, std::size_t n) {
  count_allocation();
  return __real_realloc(p, n);
}
}

void* operator new(std::size_t n) {
  count_allocation();
  if (void* p = __real_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
// operator new takes its memory from __real_malloc, which GCC does not know
// as malloc: freeing it with free is right, not a mismatch.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace safewalk::test {

long heap_allocations_during(const std::function<void()>& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

}  // namespace safewalk::test
