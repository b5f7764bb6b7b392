// Verlet neighbour lists built with a hashed cell grid, for pair ranges that differ per pair.
//
// A half list: each pair (a, b) is stored once, with b > a, in a's list; pair terms add to both
// particles (see core/pair_loop.h). The pair (a, b) needs to be visited while r_ab < R_ab = max(h0, c (h_a + h_b)/2): the pilot
// kernel h0, and the cohesive kernel H_ab = c h_ab, which is the longest range in use (c >= 1).
// The list holds every b with r_ab < R_ab + skin at build time. It stays complete while every
// particle satisfies |x_a - x_a^build| + (c/2) max(0, h_a - h_a^build) < skin/2, since then
// r_now < R_now implies r_build < R_build + skin. Each particle's neighbours are sorted by index,
// so every pair sum runs in the same order whenever the list was built: on one thread results do
// not depend on the rebuild schedule. On several threads the shares are balanced by listed pair
// counts (balanced_range), which change at rebuilds, so the per-thread partial sums, and the
// round-off, do: a run therefore rebuilds its list wherever it writes a checkpoint, as a run
// resumed from that checkpoint does when it starts (Simulation::rebuild_neighbor_list), and
// checkpoint/resume is bit-identical on any thread count.
//
// The hashed grid's cells are sized for the reach of all but a few "wide" particles, those whose
// h exceeds the rest by half or more (evaporated particles: h ~ 10 against a bulk's 2.3): each
// wide particle searches the cells its own reach covers, and every pair with a wide particle is
// taken from a wide particle's search. The list is the same set of pairs either way.
//
// Beside it the list keeps a near sub-list: the listed b with r_ab < near + skin at build time
// (near: the pilot kernel's h0), in the same order. It stays complete for the pairs within
// `near` while the displacement part of the condition above holds, and lets the pilot pass
// visit its ~h0^d share of the pairs instead of all of them (a quarter in 2-D with H = 2h).
//
// Both lists hold 32-bit indices, or, with Storage::Coded (`kernel.neighbor_list: coded`),
// 16-bit units that code a's sorted neighbours b_1 < b_2 < ... by their gaps b_1 - a,
// b_2 - b_1, ...: a gap below 2^15 is one unit; a larger one is a zero unit followed by the
// gap's high and low halves; and a unit with its top bit set, 2^15 + L, stands for the L
// indices that follow the last one without a gap (a run). Particles that lie near each other
// mostly have nearby indices (a lattice's order, kept as a drop forms), and a lattice's rows are
// runs: a 3-D particle's ~340 listed neighbours lie in some 50 rows, so its list takes about a
// hundred units instead of 340 indices. Each list is decoded into a buffer before its pass.
#pragma once

#include "core/neighbors/unit_arena.h"
#include "core/parallel.h"

#include <Eigen/Core>

#include <cstdint>
#include <utility>
#include <vector>

namespace sphdrop {

template <int D>
class NeighborList {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;

  enum class Storage { Indices, Coded };
  /// How the next builds store the lists (see above); Indices unless set.
  void set_storage(Storage storage) { storage_ = storage; }

  /// Builds the list for positions x and smoothing lengths h, with the near sub-list of reach
  /// `near` (<= h0); near = 0 leaves the sub-list empty.
  void build(const std::vector<Vec>& x, const std::vector<double>& h, double h0, double c,
             double skin, double near = 0.0);

  /// True when the list built earlier still contains every pair within range (see above);
  /// pass h = nullptr to check the displacement alone (valid for the pilot kernel h0).
  bool still_valid(const std::vector<Vec>& x, const std::vector<double>* h) const;

  /// The number of a's listed neighbours (each b > a).
  std::size_t count(std::size_t a) const { return count_[a] & ~irregular_bit; }
  /// a's neighbours, sorted by index: the stored indices, or, when the list is coded, the
  /// buffer (room for count(a)) they are decoded into.
  const std::uint32_t* neighbors(std::size_t a, std::uint32_t* buffer) const {
    return indices_of(a, begin_[a], count_[a], buffer);
  }
  /// The near sub-list of a (see above), sorted by index: its size, and its indices the same way.
  std::size_t near_count(std::size_t a) const { return near_count_[a] & ~irregular_bit; }
  const std::uint32_t* near_neighbors(std::size_t a, std::uint32_t* buffer) const {
    return indices_of(a, near_begin_[a], near_count_[a], buffer);
  }
  /// The same as vectors (for tests and diagnostics; the pair loops use reused buffers).
  std::vector<std::uint32_t> neighbor_vector(std::size_t a) const;
  std::vector<std::uint32_t> near_neighbor_vector(std::size_t a) const;
  std::size_t pair_count() const { return pairs_; }
  /// The bytes the lists (both) hold, for the memory figures.
  std::size_t bytes() const;
  double near_reach() const { return near_; }
  /// The share [lo, hi) of first particles for thread t of nt with about equal numbers of
  /// listed pairs (half lists give the low indices more pairs than the high ones).
  ThreadRange balanced_range(int t, int nt) const;
  /// The number of listed pairs of the first particles [lo, hi).
  std::size_t pairs_in(std::size_t lo, std::size_t hi) const {
    return static_cast<std::size_t>(cumulative_[hi] - cumulative_[lo]);
  }
  /// The particles [lo, end) that thread t of nt, taking the first particles balanced_range(t,
  /// nt), writes to in a pass over its pairs: those and all their listed neighbours (see
  /// PairAccumulator: a thread's scratch outside them is neither zeroed nor summed).
  WriteWindows write_windows() const {
    return {window_threads_, window_lo_.data(), window_end_.data()};
  }
  long builds() const { return builds_; }
  bool empty() const { return begin_.empty(); }

  /// The coding's units (see above): a gap below 2^15, an escape before a longer gap, a run.
  static constexpr std::uint16_t kRunBit = 0x8000, kMaxGap = 0x7FFF, kMaxRun = 0x7FFF;
  /// The 16-bit units that code the sorted neighbours b[0, n) of a (see above): encode_gaps's
  /// size, for tests and memory figures.
  static std::size_t coded_units(std::size_t a, const std::uint32_t* b, std::size_t n);
  /// Codes them into out (coded_units of them); returns the end, and whether the list has a
  /// run or an escaped gap (otherwise decode_short_gaps decodes it).
  struct Coded {
    std::uint16_t* end;
    bool runs_or_escapes;
  };
  static Coded encode_gaps(std::size_t a, const std::uint32_t* b, std::size_t n,
                           std::uint16_t* out);
  static void decode_gaps(std::size_t a, const std::uint16_t* in, std::size_t n,
                          std::uint32_t* out) {
    std::uint32_t b = static_cast<std::uint32_t>(a);
    for (std::size_t k = 0; k < n;) {
      const std::uint32_t unit = *in++;
      if (unit & kRunBit) {
        const std::uint32_t run = unit & kMaxRun;
        for (std::uint32_t i = 1; i <= run; ++i) out[k++] = b + i;
        b += run;
        continue;
      }
      std::uint32_t gap = unit;
      if (gap == 0) {  // an escaped gap of 2^15 or more
        gap = (static_cast<std::uint32_t>(in[0]) << 16) | in[1];
        in += 2;
      }
      b += gap;
      out[k++] = b;
    }
  }
  /// The same for a list without runs or escaped gaps: a prefix sum.
  static void decode_short_gaps(std::size_t a, const std::uint16_t* __restrict in, std::size_t n,
                                std::uint32_t* __restrict out) {
    std::uint32_t b = static_cast<std::uint32_t>(a);
#if defined(__clang__)  // clang 14 rejects an inscan reduction on omp simd
    for (std::size_t k = 0; k < n; ++k) out[k] = b += in[k];
#else
#pragma omp simd reduction(inscan, + : b)
    for (std::size_t k = 0; k < n; ++k) {
      b += in[k];
#pragma omp scan inclusive(b)
      out[k] = b;
    }
#endif
  }

 private:
  Storage storage_ = Storage::Indices, built_storage_ = Storage::Indices;
  // each thread's particles' lists live in that thread's buffer (no copy into one array): the
  // indices, or the coded gaps
  std::vector<PerThread<std::vector<std::uint32_t>>> thread_indices_, thread_near_indices_;
  std::vector<PerThread<UnitArena>> thread_units_, thread_near_units_;
  std::vector<PerThread<std::vector<std::uint32_t>>> thread_sorted_;  // one particle's, while building
  std::vector<PerThread<std::vector<std::int64_t>>> thread_flags_;    // one bucket's distance tests
  std::vector<PerThread<std::vector<std::uint64_t>>> thread_sort_bits_;  // one list's, sorting it
  std::vector<const void*> begin_, near_begin_;  // into the indices or the units
  // the counts, with irregular_bit set where a coded list has a run or an escaped gap
  static constexpr std::uint32_t irregular_bit = 1u << 31;
  std::vector<std::uint32_t> count_, near_count_;
  const std::uint32_t* indices_of(std::size_t a, const void* begin, std::uint32_t count,
                                  std::uint32_t* buffer) const {
    if (built_storage_ == Storage::Indices) return static_cast<const std::uint32_t*>(begin);
    decode_units(a, static_cast<const std::uint16_t*>(begin), count, buffer);
    return buffer;
  }
  /// Out of line: inlined into every pass, the decoding loops made GCC stop inlining the
  /// passes' own code (grad_h ran 37 % slower).
  [[gnu::noinline]] static void decode_units(std::size_t a, const std::uint16_t* units,
                                             std::uint32_t count, std::uint32_t* buffer) {
    if (count & irregular_bit)
      decode_gaps(a, units, count & ~irregular_bit, buffer);
    else
      decode_short_gaps(a, units, count, buffer);
  }
  std::vector<std::uint64_t> cumulative_;  // pairs listed before particle a
  std::vector<std::uint32_t> reach_end_;   // one past a's last listed neighbour (a + 1 if none)
  int window_threads_ = 0;                 // write_windows() for this many threads
  std::vector<std::size_t> window_lo_, window_end_;
  std::size_t pairs_ = 0;
  std::vector<Vec> x_build_;
  std::vector<double> h_build_;
  double c_ = 2.0, skin_ = 0.0, near_ = 0.0;
  long builds_ = 0;
  /// The h above which a particle is wide (see build): the largest h but for the
  /// max(8, N/1000) largest, if those exceed it by half or more; else the largest h (none wide).
  double wide_threshold(const std::vector<double>& h);
  /// Fills wide_pairs_/wide_start_ from the wide particles' searches.
  void list_wide_pairs(const std::vector<Vec>& x, const std::vector<double>& h, double h0,
                       double c, double skin, double inv_cell, std::uint32_t mask);

  // scratch for the hashed grid (kept to avoid reallocation)
  std::vector<std::uint32_t> bucket_of_, bucket_start_, sorted_;
  std::vector<std::uint32_t> counts_;
  std::vector<double> h_scratch_;
  std::vector<unsigned char> wide_;
  std::vector<std::uint32_t> wide_start_, wide_pairs_;  // pairs found by wide searches, by lower index
  std::vector<std::pair<std::uint32_t, std::uint32_t>> wide_found_;
  std::vector<std::uint32_t> wide_buckets_;
};

/// The O(N^2) reference: every b > a with r_ab < max(h0, c (h_a + h_b)/2) + skin, sorted.
template <int D>
std::vector<std::vector<std::uint32_t>> brute_force_neighbors(
    const std::vector<Eigen::Matrix<double, D, 1>>& x, const std::vector<double>& h, double h0,
    double c, double skin);

}  // namespace sphdrop
