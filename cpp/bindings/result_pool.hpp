// The memory of plan()'s results from Python, kept for the next run.
//
// A fresh result is memory the kernel must map and zero page by page as the
// loop first writes it; glibc may hand a freed result of some MB back to the
// kernel, and a run that follows pays that again (up to 10-15% of a PUMA560
// run of 100,000 steps when results are dropped between runs;
// benchmarks/page_faults.py). plan() from Python takes one block
// for its four arrays from here, and the block comes back when the last array
// of the result is gone. One freed block of at most kMaxKept bytes is kept;
// a run reuses it when it needs at least half of it.
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>

namespace taylorik::bindings {

class ResultPool {
 public:
  /// Blocks larger than this (bytes) go back to the system at once.
  static constexpr std::size_t kMaxKept = std::size_t(64) << 20;

  struct Block {
    std::unique_ptr<double[]> data;
    std::size_t size = 0;  ///< doubles
  };

  static ResultPool& instance() {
    static ResultPool* pool = new ResultPool;  // never destroyed: arrays may outlive static destructors
    return *pool;
  }

  /// A block of at least n doubles (uninitialised).
  Block take(std::size_t n) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (kept_.data && kept_.size >= n && kept_.size <= 2 * n) {
        Block reused = std::move(kept_);
        kept_ = Block{};
        return reused;
      }
    }
    return {std::unique_ptr<double[]>(new double[n]), n};
  }

  /// Return a block; it replaces the one kept, if it is not too large.
  void give(Block block) {
    if (block.size * sizeof(double) > kMaxKept) return;
    std::lock_guard<std::mutex> lock(mutex_);
    kept_ = std::move(block);
  }

 private:
  std::mutex mutex_;
  Block kept_;
};

}  // namespace taylorik::bindings
