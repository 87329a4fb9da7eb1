// Large arrays on transparent huge pages (internal to the library, not installed).
//
// The first touch of every 4 KiB page of a fresh array is a page fault. Reading a 1M-hex mesh
// fills about 150 MB of fresh arrays, some 40,000 faults, and on a virtual machine those
// dominate the reading time. Asking the kernel for 2 MiB pages (madvise MADV_HUGEPAGE, which
// takes effect under Linux's transparent-huge-page modes "always" and "madvise", the latter
// Debian's default) cuts the faults 512-fold. Elsewhere, or for small arrays, this does nothing.
#pragma once
#include <cstddef>
#include <vector>

namespace hexflow {

// Advises huge pages for the 2 MiB-aligned part of [p, p + bytes) when bytes >= 4 MiB. Only the
// pages not yet touched are affected, so call it before the array is filled.
void advise_huge_pages(const void* p, std::size_t bytes);

// v.reserve(n), then the advice for the reserved storage.
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

// v.resize(n) (value-initialised elements) on storage advised before it is filled.
template <class T>
void resize_huge(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) {
    std::vector<T> fresh;
    reserve_huge(fresh, n);
    fresh.assign(v.begin(), v.end());
    v.swap(fresh);
  }
  v.resize(n);
}

}  // namespace hexflow
