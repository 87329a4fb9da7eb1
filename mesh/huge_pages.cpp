#include "mesh/huge_pages_detail.h"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace hexflow {

void advise_huge_pages(const void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (p == nullptr || bytes < 2 * kHuge) return;
  const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t begin = (a + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (a + bytes) & ~(kHuge - 1);
  // A failure (no THP in this kernel, a range we may not advise) only means no advice.
  if (end > begin) (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace hexflow
