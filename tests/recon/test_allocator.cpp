// retain_freed_memory: a large block freed and allocated again is served
// from memory the process already has, without new page faults.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstring>
#include <memory>
#include <vector>

#include "recon/allocator.h"

namespace {
long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}
// Allocates six 8 MiB blocks at once (a frame's tetrahedra, facets and
// meshes), writes every byte, frees them; the minor faults that took.
long faults_of_a_frame() {
  constexpr std::size_t kBytes = 8u << 20;
  const long before = minor_faults();
  {
    std::vector<std::unique_ptr<char[]>> blocks;
    for (int i = 0; i < 6; ++i) {
      blocks.emplace_back(new char[kBytes]);
      std::memset(blocks.back().get(), 1, kBytes);
    }
    volatile char sink = blocks.back()[kBytes - 1];
    (void)sink;
  }
  return minor_faults() - before;
}
}  // namespace

TEST(Allocator, FreedBlocksAreReusedWithoutPageFaults) {
  if (!rvbench::recon::retain_freed_memory())
    GTEST_SKIP() << "not glibc's allocator (e.g. a sanitizer build)";
  faults_of_a_frame();  // the first time the pages are new
  faults_of_a_frame();
  // 48 MiB is 12288 pages of 4 KiB. With glibc's defaults the 48 MiB freed
  // at the heap's top exceed the (adapted) trim threshold and are returned,
  // so every frame faults them in again (measured: about 12300); retained,
  // a handful.
  EXPECT_LT(faults_of_a_frame(), 500);
}
