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

// Faults the whole 2 MB pages inside [data, data + bytes) in, as a first write would, a
// chunk per task of the caller's TBB arena: on a virtual machine the first touch of memory
// the host has not backed yet is slow on any vCPU, page by page, so faulting a large buffer
// in from several threads takes a fraction of the time one thread's first writes would. The
// contents stay as they are. Only for memory the caller writes whole right after (it is
// resident from then on); does nothing for small blocks or where the kernel cannot
// prefault (the first writes then fault as before).
void prefault(void* data, size_t bytes);

// v = n copies of value, in one allocation advised and prefaulted as above.
template <class T>
void assign_advised(std::vector<T>& v, size_t n, const T& value) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
    prefault(v.data(), n * sizeof(T));
  }
  v.assign(n, value);
}

}  // namespace mesh
