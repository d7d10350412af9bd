#include "seams/mesh/huge_pages.h"

#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

namespace mesh {
namespace {

constexpr size_t kMB = size_t{1} << 20;

// A fresh anonymous mapping of `bytes`, unmapped at the end of the scope.
struct Mapping {
  explicit Mapping(size_t n) : bytes(n) {
    void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    data = p == MAP_FAILED ? nullptr : static_cast<uint8_t*>(p);
  }
  ~Mapping() {
    if (data) munmap(data, bytes);
  }
  // Pages of [from, from + n) the kernel holds in memory.
  size_t resident_pages(const uint8_t* from, size_t n) const {
    const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
    std::vector<unsigned char> in(n / page);
    if (mincore(const_cast<uint8_t*>(from), n, in.data()) != 0) return 0;
    size_t count = 0;
    for (unsigned char c : in) count += c & 1;
    return count;
  }
  size_t bytes;
  uint8_t* data = nullptr;
};

TEST(Prefault, KeepsTheContents) {
  std::vector<uint32_t> v(6 * kMB);  // 24 MB, not aligned to 2 MB in general
  for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<uint32_t>(i * 2654435761u);
  prefault(v.data(), v.size() * sizeof(uint32_t));
  prefault(reinterpret_cast<uint8_t*>(v.data()) + 1, v.size() * sizeof(uint32_t) - 1);  // an odd start
  size_t wrong = 0;
  for (size_t i = 0; i < v.size(); ++i) wrong += v[i] != static_cast<uint32_t>(i * 2654435761u);
  EXPECT_EQ(wrong, 0u);
}

TEST(Prefault, MakesTheWholeHugePagesResident) {
  const size_t huge = 2 * kMB;
  Mapping m(20 * kMB);
  ASSERT_NE(m.data, nullptr);
  // The whole 2 MB pages inside [data + 1 MB, data + 19 MB): at least 7 of them (14 MB).
  uint8_t* from = m.data + kMB;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(from) + huge - 1) & ~(huge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(from) + 18 * kMB) & ~(huge - 1);
  ASSERT_GE(end - begin, 7 * huge);
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  EXPECT_EQ(m.resident_pages(m.data, m.bytes), 0u);  // nothing touched yet
  prefault(from, 18 * kMB);
  // Where the kernel cannot prefault (before Linux 5.14), nothing happens: the first writes
  // fault the pages as without the call.
  Mapping probe(page);
  ASSERT_NE(probe.data, nullptr);
  if (madvise(probe.data, page, MADV_POPULATE_WRITE) != 0) {
    EXPECT_EQ(m.resident_pages(m.data, m.bytes), 0u);
    return;
  }
  EXPECT_EQ(m.resident_pages(reinterpret_cast<uint8_t*>(begin), end - begin), (end - begin) / page);
  // Outside them (the partial pages at both ends) nothing is touched, nor is any byte changed.
  EXPECT_EQ(m.resident_pages(m.data, begin - reinterpret_cast<uintptr_t>(m.data)), 0u);
  size_t nonzero = 0;
  for (uintptr_t p = begin; p < end; p += 4096) nonzero += *reinterpret_cast<const uint8_t*>(p) != 0;
  EXPECT_EQ(nonzero, 0u);
}

TEST(Prefault, SmallBlocksAreLeftAlone) {
  Mapping m(8 * kMB);
  ASSERT_NE(m.data, nullptr);
  prefault(m.data, 6 * kMB);  // under 8 MB: the allocator's own pages, not worth a task each
  EXPECT_EQ(m.resident_pages(m.data, m.bytes), 0u);
}

TEST(AssignAdvised, HoldsNCopiesOfTheValue) {
  std::vector<float> v = {1.0f, 2.0f};
  assign_advised(v, 5 * kMB, 0.25f);  // 20 MB: advised and prefaulted
  ASSERT_EQ(v.size(), 5 * kMB);
  size_t wrong = 0;
  for (float x : v) wrong += x != 0.25f;
  EXPECT_EQ(wrong, 0u);
  assign_advised(v, 3, -1.0f);  // within the capacity: the same storage
  EXPECT_EQ(v, (std::vector<float>{-1.0f, -1.0f, -1.0f}));
}

}  // namespace
}  // namespace mesh
