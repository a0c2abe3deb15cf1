// keepFreedMemoryInProcess: freed blocks stay in the process's heap instead of going back to the
// kernel, and PIDLOC_KEEP_FREED_MEMORY=0 leaves glibc's defaults; the resident-set readings.
#include "pidloc/io/process_memory.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <vector>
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

namespace pidloc {
namespace {
// 200 MiB touched shows in the resident set and in its peak.
TEST(ProcessMemory, ResidentSetFollowsTouchedMemory) {
  const std::optional<double> before = residentMegabytes();
  ASSERT_TRUE(before);
  std::vector<char> block(200u << 20);
  for (std::size_t i = 0; i < block.size(); i += 4096) block[i] = char(i);
  const std::optional<double> during = residentMegabytes();
  ASSERT_TRUE(during);
  EXPECT_GT(*during - *before, 150.0);
  EXPECT_GE(*peakResidentMegabytes(), *during - 1.0);
  EXPECT_EQ(block[4096], char(4096));
}
}  // namespace
}  // namespace pidloc
