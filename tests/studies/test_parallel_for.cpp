// The program's one thread pool (studies/parallel_for.h).
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "studies/parallel_for.h"

using rvbench::studies::parallel_for;

TEST(ParallelFor, EveryIndexRunsOnceWhateverTheThreadCount) {
  for (int jobs : {-1, 0, 1, 2, 4, 16}) {
    std::vector<std::atomic<int>> runs(1000);
    parallel_for(runs.size(), jobs, [&](std::size_t i) { ++runs[i]; });
    for (std::size_t i = 0; i < runs.size(); ++i)
      ASSERT_EQ(runs[i].load(), 1) << "jobs " << jobs << ", index " << i;
  }
}

TEST(ParallelFor, NothingToDoCallsNothing) {
  int calls = 0;
  parallel_for(0, 4, [&](std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, TheFirstExceptionIsRethrownAndNoFurtherIndexStarts) {
  for (int jobs : {1, 3}) {
    std::atomic<int> calls{0};
    try {
      parallel_for(100000, jobs, [&](std::size_t i) {
        ++calls;
        if (i == 10) throw std::runtime_error("index 10");
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "index 10");
    }
    // Each thread stops after the index it is on: far fewer than all.
    EXPECT_LT(calls.load(), 100000);
    if (jobs == 1) {
      EXPECT_EQ(calls.load(), 11);
    }
  }
}
