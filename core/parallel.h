// Helpers for the engine's OpenMP loops: thread shares, per-thread objects on their own cache
// lines, reused buffers.
#pragma once

#include "core/uninitialised_allocator.h"

#include <cstddef>
#include <vector>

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

/// A per-thread object on its own cache line. Containers that threads fill concurrently must
/// not share the line holding their end pointers: with the vectors' headers side by side, every
/// push_back of one thread invalidates the other's line (measured: 30 % of the run time).
template <class T>
struct alignas(64) PerThread {
  T value;
};

/// Keeps a reused buffer's capacity near its need: after growth by doubling (or a spike) it is
/// cut back to 1.15 x its size, so later small growth does not reallocate.
template <class T, class Alloc>
void trim_capacity(std::vector<T, Alloc>& v) {
  if (v.capacity() <= v.size() + v.size() / 2 + 1024) return;
  std::vector<T, Alloc> trimmed;
  trimmed.reserve(v.size() + v.size() / 8 + 64);
  trimmed.assign(v.begin(), v.end());
  v.swap(trimmed);
}

}  // namespace sphdrop
