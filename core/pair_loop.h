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

class PairAccumulator {
 public:
  /// Calls body(t, nt, out) on every thread, where out is that thread's zeroed array of
  /// n * width doubles (particle a's slots at out + a * width); then writes the per-particle
  /// sums over threads to result (n * width doubles).
  template <class Body>
  void accumulate(std::size_t n, int width, double* result, Body&& body) {
    const int max_threads = omp_get_max_threads();
    if (static_cast<int>(scratch_.size()) < max_threads) scratch_.resize(max_threads);
    const std::size_t len = n * static_cast<std::size_t>(width);
#pragma omp parallel num_threads(max_threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      std::vector<double>& mine = scratch_[t];
      if (mine.size() < len) mine.resize(len);  // grows once, on the first evaluation
      std::fill(mine.begin(), mine.begin() + len, 0.0);
      body(t, nt, mine.data());
#pragma omp barrier
      const ThreadRange range(len, t, nt);
      for (std::size_t i = range.lo; i < range.hi; ++i) {
        double sum = scratch_[0][i];
        for (int s = 1; s < nt; ++s) sum += scratch_[s][i];
        result[i] = sum;
      }
    }
  }

 private:
  std::vector<std::vector<double>> scratch_;
};

}  // namespace sphdrop
