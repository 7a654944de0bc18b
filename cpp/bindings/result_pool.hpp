// The memory of plan()'s arrays from Python, kept for the next run.
//
// A fresh array of some 100 kB or more is memory the kernel must map and zero
// page by page as it is first written; glibc hands such a block back to the
// kernel when it is freed, and a run that follows pays that again: up to
// 10-15% of a PUMA560 run of 100,000 steps when results are dropped between
// runs (benchmarks/page_faults.py), and more than half of sampling a path of
// 10,000 samples. plan() from Python takes its result's arrays as one block
// from here, and its path samples as more (taylorik._core.empty_rows: two for
// a shape's points and velocities, two more for a rotated placement, and
// plan_samples' copies of a caller's arrays); a block comes back when the last
// array on it is gone. Up to kMaxBlocks freed
// blocks, kMaxKept bytes in all, are kept (the oldest go first); a request
// reuses the smallest kept block of at least its size and at most twice it.
#pragma once

#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>

namespace taylorik::bindings {

class ResultPool {
 public:
  /// Bytes kept at most (a larger block goes back to the system at once).
  static constexpr std::size_t kMaxKept = std::size_t(64) << 20;
  /// Blocks kept at most: a run's result and samples, and the run before's.
  static constexpr std::size_t kMaxBlocks = 8;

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
      auto best = kept_.end();
      for (auto it = kept_.begin(); it != kept_.end(); ++it) {
        if (it->size >= n && it->size <= 2 * n && (best == kept_.end() || it->size < best->size)) best = it;
      }
      if (best != kept_.end()) {
        Block reused = std::move(*best);
        kept_.erase(best);
        bytes_ -= reused.size * sizeof(double);
        return reused;
      }
    }
    return {std::unique_ptr<double[]>(new double[n]), n};
  }

  /// Return a block: it is kept, and the oldest kept go while over the limits.
  void give(Block block) {
    const std::size_t bytes = block.size * sizeof(double);
    if (!block.data || bytes > kMaxKept) return;  // a run that failed before its rows gives none
    std::lock_guard<std::mutex> lock(mutex_);
    kept_.push_back(std::move(block));
    bytes_ += bytes;
    while (kept_.size() > kMaxBlocks || bytes_ > kMaxKept) {
      bytes_ -= kept_.front().size * sizeof(double);
      kept_.pop_front();
    }
  }

 private:
  std::mutex mutex_;
  std::deque<Block> kept_;  // oldest first
  std::size_t bytes_ = 0;
};

}  // namespace taylorik::bindings
