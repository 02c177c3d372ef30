// ChunkRanges: every chunk of every range is handed out exactly once, whichever end it is taken
// from and however the takers race (the engine's finishing pass relies on it: a chunk taken twice
// would kick its particles twice, a chunk lost would leave them unintegrated).
#include "dem/chunk_ranges.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace gi::dem {
namespace {

TEST(ChunkRanges, FrontGivesAscendingBackDescendingAndEmptyGivesMinusOne) {
  ChunkRanges r(2);
  r.reset(0, 3);
  r.reset(1, 0);
  EXPECT_EQ(r.take(1, true), -1);
  EXPECT_EQ(r.take(1, false), -1);
  EXPECT_EQ(r.take(0, true), 0);
  EXPECT_EQ(r.take(0, false), 2);
  EXPECT_EQ(r.take(0, true), 1);
  EXPECT_EQ(r.take(0, true), -1);
  EXPECT_EQ(r.take(0, false), -1);
  r.reset(0, 2);  // reusable after a reset
  EXPECT_EQ(r.take(0, false), 1);
  EXPECT_EQ(r.take(0, false), 0);
  EXPECT_EQ(r.take(0, false), -1);
}

// Two threads take from the two ends of the same ranges at once, the worst case of contention:
// each chunk must come out once, and between them the two ends must cover every range.
TEST(ThreadsChunkRanges, EveryChunkIsTakenExactlyOnceWhenBothEndsRace) {
  constexpr int kRanges = 3;
  constexpr std::uint32_t kChunks = 20000;
  for (int round = 0; round < 20; ++round) {
    ChunkRanges r(kRanges);
    for (int i = 0; i < kRanges; ++i) r.reset(i, kChunks);
    std::vector<std::atomic<int>> taken(kRanges * kChunks);
    std::atomic<int> ready{0};
    auto taker = [&](bool front) {
      ready.fetch_add(1);
      while (ready.load() < 2) {
      }
      for (int i = 0; i < kRanges; ++i)
        for (long c; (c = r.take(i, front)) >= 0;) taken[i * kChunks + c].fetch_add(1);
    };
    std::thread a(taker, true), b(taker, false);
    a.join(), b.join();
    int wrong = 0;
    for (const auto& t : taken) wrong += t.load() != 1;
    ASSERT_EQ(wrong, 0) << "round " << round;
  }
}

}  // namespace
}  // namespace gi::dem
