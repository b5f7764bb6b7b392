// The pair-loop driver. Every pair term of the model is antisymmetric or symmetric in (a, b),
// so each pair is evaluated once and its contributions are added to both particles. Threads
// work on contiguous ranges of first particles and add into their own scratch arrays; the sums
// are then reduced per particle in thread order. The result is deterministic for a given
// thread count and does not depend on when the neighbour list was rebuilt.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace sphdrop {

/// Contiguous share [lo, hi) of n items for thread t of nt.
struct ThreadRange {
  std::size_t lo, hi;
  ThreadRange(std::size_t n, int t, int nt) : lo(n * t / nt), hi(n * (t + 1) / nt) {}
};

/// A per-thread object on its own cache line. Containers that threads fill concurrently must
/// not share the line holding their end pointers: with the vectors' headers side by side, every
/// push_back of one thread invalidates the other's line (measured: 30 % of the run time).
template <class T>
struct alignas(64) PerThread {
  T value;
};

/// Keeps a reused buffer's capacity near its need: after growth by doubling (or a spike) it is
/// cut back to 1.15 x its size, so later small growth does not reallocate.
template <class T>
void trim_capacity(std::vector<T>& v) {
  if (v.capacity() <= v.size() + v.size() / 2 + 1024) return;
  std::vector<T> trimmed;
  trimmed.reserve(v.size() + v.size() / 8 + 64);
  trimmed.assign(v.begin(), v.end());
  v.swap(trimmed);
}

class PairAccumulator {
 public:
  /// In one parallel region: calls body(t, nt, out) on every thread, where out is that
  /// thread's zeroed array of n * kWidth doubles (particle a's slots at out + a * kWidth);
  /// then, after a barrier, finish(a, sums) for every particle with its slots summed over
  /// threads in thread order.
  template <int kWidth, class Body, class Finish>
  void accumulate(std::size_t n, Body&& body, Finish&& finish) {
    constexpr std::size_t width = kWidth;
    const int max_threads = omp_get_max_threads();
    if (static_cast<int>(scratch_.size()) < max_threads) scratch_.resize(max_threads);
    const std::size_t len = n * width;
#pragma omp parallel num_threads(max_threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      std::vector<double>& mine = scratch_[t].value;
      if (mine.size() < len) mine.resize(len);  // grows once, on the first evaluation
      std::fill(mine.begin(), mine.begin() + len, 0.0);
      body(t, nt, mine.data());
#pragma omp barrier
      const ThreadRange range(n, t, nt);
      double sums[kWidth] = {};
      for (std::size_t a = range.lo; a < range.hi; ++a) {
        const std::size_t at = a * width;
        for (std::size_t w = 0; w < width; ++w) {
          double sum = scratch_[0].value[at + w];
          for (int s = 1; s < nt; ++s) sum += scratch_[s].value[at + w];
          sums[w] = sum;
        }
        finish(a, static_cast<const double*>(sums));
      }
    }
  }

 private:
  std::vector<PerThread<std::vector<double>>> scratch_;
};

}  // namespace sphdrop
