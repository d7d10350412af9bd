#pragma once
// Transparent huge pages for large buffers (atlases, factorizations).
#include <cstddef>
#include <vector>

namespace mesh {

// Asks the kernel to back the whole 2 MB pages inside [data, data + bytes) with transparent
// huge pages when they are first touched; call it before the first write. Allocations this
// large are fresh mappings every time (the allocator returns them to the system when freed),
// and faulting an atlas in 4 KB at a time costs about as much as baking it: a huge page is one
// fault instead of 512. Only a hint about memory the caller owns, so nothing process-wide
// changes; where the system has no huge pages it does nothing.
void advise_huge_pages(void* data, size_t bytes);

// v = n copies of value, in one allocation advised as above.
template <class T>
void assign_advised(std::vector<T>& v, size_t n, const T& value) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.assign(n, value);
}

}  // namespace mesh
