// Helpers for the engine's OpenMP loops: thread shares, per-thread objects on their own cache
// lines.
#pragma once

#include <omp.h>

#include <cstddef>

namespace sphdrop {

/// Contiguous share [lo, hi) of n items for thread t of nt.
struct ThreadRange {
  std::size_t lo, hi;
  ThreadRange(std::size_t n, int t, int nt) : lo(n * t / nt), hi(n * (t + 1) / nt) {}
};

/// For each of `threads` threads, the items [lo[t], end[t]) it writes to in a pass (a neighbour
/// list's write_windows()); threads = 0: unknown, every thread may write to every item.
struct WriteWindows {
  int threads = 0;
  const std::size_t* lo = nullptr;
  const std::size_t* end = nullptr;
};

/// How long a loop over particles must be before it runs on the OpenMP threads: waking them
/// costs about 2.3 us a parallel region on this machine's 2 threads, and 1.2 us even with one
/// (bench/experiments/fork_join.cpp); a loop of a few operations an item pays for that from
/// some thousands of items.
enum class LoopCost : std::size_t { few_operations = 4096 };

/// Whether a loop over n items of this cost runs in the calling thread: below the cost's
/// threshold, or with one OpenMP thread.
inline bool in_this_thread(std::size_t n, LoopCost cost) {
  return n < static_cast<std::size_t>(cost) || omp_get_max_threads() == 1;
}

/// f(a) for every a in [0, n), items independent of each other: on the OpenMP threads (static
/// shares) unless in_this_thread(n, cost). The result is the same either way.
template <class F>
void for_each_item(std::size_t n, LoopCost cost, F&& f) {
  if (in_this_thread(n, cost)) {
    for (std::size_t a = 0; a < n; ++a) f(a);
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) f(a);
}

/// The cores this process may run on (its CPU affinity; at least 1).
int available_cores();

/// Whether the calling thread's OpenMP team leaves one of this process's cores free, so that a
/// helper thread beside its parallel regions (a frame's drawing) takes no core from the team.
inline bool core_beside_team() { return omp_get_max_threads() < available_cores(); }

/// A per-thread object on its own cache line. Containers that threads fill concurrently must
/// not share the line holding their end pointers: with the vectors' headers side by side, every
/// push_back of one thread invalidates the other's line (measured: 30 % of the run time).
template <class T>
struct alignas(64) PerThread {
  T value;
};

}  // namespace sphdrop
