// retain_freed_memory (trainers/memory.h): large blocks come from the heap instead of mmap,
// and freeing them does not hand the pages back, so the next step reuses them. Read off
// glibc's own counters (mallinfo2: hblks = blocks served by mmap, arena = heap bytes).
#include <malloc.h>

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

#include "geomloss/trainers/memory.h"

namespace geomloss::trainers {
namespace {

constexpr std::size_t kBlock = 96u << 20;  // above glibc's largest mmap threshold (32 MB)

TEST(RetainFreedMemory, LargeBlocksComeFromTheHeapAndStayAfterFree) {
  // The default policy first, as a control: a 96 MB block is mmap'd.
  {
    const std::size_t before = mallinfo2().hblks;
    void* p = std::malloc(kBlock);
    ASSERT_NE(p, nullptr);
    std::memset(p, 1, 4096);
    EXPECT_EQ(mallinfo2().hblks, before + 1) << "glibc's default no longer mmaps 96 MB blocks";
    std::free(p);
  }
  retain_freed_memory();
  const std::size_t mapped_before = mallinfo2().hblks;
  void* p = std::malloc(kBlock);
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, kBlock);
  EXPECT_EQ(mallinfo2().hblks, mapped_before) << "the block was mmap'd";
  EXPECT_GE(mallinfo2().arena, kBlock);
  std::free(p);
  EXPECT_GE(mallinfo2().arena, kBlock) << "freeing trimmed the heap";
  // The next block of that size reuses the freed pages: the heap does not grow.
  const std::size_t arena = mallinfo2().arena;
  void* q = std::malloc(kBlock);
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(mallinfo2().arena, arena);
  std::free(q);
  retain_freed_memory();  // idempotent
  EXPECT_EQ(mallinfo2().hblks, mapped_before);
}

}  // namespace
}  // namespace geomloss::trainers
