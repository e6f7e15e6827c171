// Counting heap allocations in a test binary: malloc, calloc, realloc and operator new are
// interposed (glibc's __libc_* do the work) and counted while g_counting is set.
// Include in exactly one file of a test binary: it defines the global allocation functions.
#pragma once

#include <cstdlib>
#include <new>

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void __libc_free(void*);

namespace {
volatile bool g_counting = false;
volatile long g_allocations = 0;
}  // namespace

extern "C" void* malloc(size_t n) {
  if (g_counting) g_allocations = g_allocations + 1;
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  if (g_counting) g_allocations = g_allocations + 1;
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  if (g_counting) g_allocations = g_allocations + 1;
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }

void* operator new(size_t n) {
  if (g_counting) g_allocations = g_allocations + 1;
  void* p = __libc_malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }
