// keepFreedMemoryInProcess: freed blocks stay in the process's heap instead of going back to the
// kernel, and PIDLOC_KEEP_FREED_MEMORY=0 leaves glibc's defaults.
#include "pidloc/io/process_memory.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace pidloc {
namespace {

TEST(ProcessMemory, TurnedOffByTheEnvironment) {
  ::setenv("PIDLOC_KEEP_FREED_MEMORY", "0", 1);
  EXPECT_FALSE(keepFreedMemoryInProcess());
  ::unsetenv("PIDLOC_KEEP_FREED_MEMORY");
}

#if defined(__GLIBC__)
TEST(ProcessMemory, AFreedTensorSizedBlockStaysInTheHeap) {
  ASSERT_TRUE(keepFreedMemoryInProcess());
  // 16 MiB, the size of a large activation: with glibc's defaults it would be mmapped and
  // unmapped again on free; now it comes from the heap and its pages stay there when freed.
  constexpr std::size_t kBytes = 16u << 20;
  const struct mallinfo2 before = mallinfo2();
  {
    std::unique_ptr<char[]> block(new char[kBytes]);
    std::memset(block.get(), 1, kBytes);
    EXPECT_EQ(mallinfo2().hblkhd, before.hblkhd) << "the block was mmapped";
  }
  EXPECT_GE(mallinfo2().fordblks, kBytes) << "the freed block went back to the kernel";
}
#endif

}  // namespace
}  // namespace pidloc
