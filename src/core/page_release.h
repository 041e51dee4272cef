// Returning the memory of a large array's consumed part to the kernel before the array itself
// is freed, so that a copy or conversion that reads one array front to back while it writes
// another never holds both in full.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>

namespace illum {

// Drops the whole pages inside [begin, end) from the process (MADV_DONTNEED): they read back as
// zeros if touched again. Only for memory the caller owns, will not read again and frees (the
// allocator may reuse it afterwards; it never relies on the contents of memory it handed out).
// Partial pages at either end are kept. Returns the end of the released range, or `begin` when
// no whole page fits: pass it as the next call's `begin` to release a growing prefix.
inline const void* releaseConsumedPages(const void* begin, const void* end) {
  static const uintptr_t page = uintptr_t(::sysconf(_SC_PAGESIZE));
  const uintptr_t b = (uintptr_t(begin) + page - 1) & ~(page - 1);
  const uintptr_t e = uintptr_t(end) & ~(page - 1);
  if (e <= b) return begin;
  ::madvise(reinterpret_cast<void*>(b), e - b, MADV_DONTNEED);
  return reinterpret_cast<const void*>(e);
}

// Releases [released, consumed) when at least `step` bytes have accumulated; returns the new
// released position (pass the whole-array end with step 0 to finish).
inline const char* releaseConsumedPrefix(const char* released, const char* consumed, size_t step) {
  if (consumed <= released || size_t(consumed - released) < step) return released;
  return static_cast<const char*>(releaseConsumedPages(released, consumed));
}

}  // namespace illum
