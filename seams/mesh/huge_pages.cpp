#include "seams/mesh/huge_pages.h"

#include <sys/mman.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdint>

namespace mesh {
namespace {

constexpr uintptr_t kHuge = uintptr_t{1} << 21;

// The whole 2 MB pages inside [data, data + bytes): begin == end when there is none.
struct HugeRange {
  uintptr_t begin = 0, end = 0;
};

HugeRange huge_range(void* data, size_t bytes) {
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  return begin < end ? HugeRange{begin, end} : HugeRange{};
}

}  // namespace

void advise_huge_pages(void* data, size_t bytes) {
#ifdef MADV_HUGEPAGE
  if (data == nullptr || bytes < 4 * kHuge) return;  // smaller blocks mostly live in the allocator's own pages
  const HugeRange r = huge_range(data, bytes);
  if (r.begin < r.end) madvise(reinterpret_cast<void*>(r.begin), r.end - r.begin, MADV_HUGEPAGE);  // a hint: failure is harmless
#else
  (void)data;
  (void)bytes;
#endif
}

void prefault(void* data, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  constexpr size_t kChunkPages = 2;  // 4 MB a task: a few tasks per core even for an 8 MB block
  if (data == nullptr || bytes < 4 * kHuge) return;
  const HugeRange r = huge_range(data, bytes);
  const size_t pages = (r.end - r.begin) / kHuge;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pages, kChunkPages), [&](const tbb::blocked_range<size_t>& chunk) {
    // Failure (a kernel before 5.14) is harmless: the first writes fault the pages instead.
    madvise(reinterpret_cast<void*>(r.begin + chunk.begin() * kHuge), chunk.size() * kHuge, MADV_POPULATE_WRITE);
  });
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace mesh
