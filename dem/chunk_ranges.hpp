// Work sharing over contiguous ranges that keeps each thread on its own range.
//
// Every range is a run of chunks, taken from its front by the thread it belongs to and, once
// that thread has finished its own, from the back by the others. The two vCPUs of this machine
// change speed by up to 40 % within minutes (docs/benchmarks.md), so a static cut leaves the
// faster thread waiting; taking from the far end moves only the chunks the slower thread would
// have reached last, so most of each range stays with the core whose cache holds it.
//
// A claim is one compare-and-swap of the range's (front, back) pair, so each chunk is taken
// exactly once. Relaxed order suffices: the claims only divide the work, and the data the chunks
// touch is ordered by the enclosing parallel region. Which thread runs a chunk changes from run
// to run; callers keep their results independent of it (the engine's finishing pass finishes a
// particle from its own data only, and reduces by max and min).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

namespace gi::dem {

class ChunkRanges {
 public:
  explicit ChunkRanges(int ranges) : claims_(new Claim[static_cast<std::size_t>(ranges)]) {}

  // Range `range` holds chunks [0, chunks); call before the threads start taking.
  void reset(int range, std::uint32_t chunks) {
    claims_[range].front_back.store(std::uint64_t{chunks}, std::memory_order_relaxed);
  }

  // A chunk of range `range`, from the front (its own thread) or the back (another); -1 when
  // the range is empty.
  long take(int range, bool front) {
    std::atomic<std::uint64_t>& fb = claims_[range].front_back;
    std::uint64_t w = fb.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint64_t f = w >> 32, b = w & 0xffffffffu;
      if (f >= b) return -1;
      const std::uint64_t next = front ? ((f + 1) << 32) | b : (f << 32) | (b - 1);
      if (fb.compare_exchange_weak(w, next, std::memory_order_relaxed))
        return static_cast<long>(front ? f : b - 1);
    }
  }

 private:
  struct alignas(64) Claim {  // one cache line each: the threads claim from different ranges
    std::atomic<std::uint64_t> front_back{0};
  };
  std::unique_ptr<Claim[]> claims_;
};

}  // namespace gi::dem
