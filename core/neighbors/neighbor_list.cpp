#include "core/neighbors/neighbor_list.h"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <omp.h>

namespace sphdrop {

namespace {

std::uint32_t bucket_hash(const long long* cell, int dim, std::uint32_t mask) {
  std::uint64_t hsh = 1469598103934665603ull;
  for (int d = 0; d < dim; ++d) {
    hsh ^= static_cast<std::uint64_t>(cell[d]) * 0x9E3779B97F4A7C15ull;
    hsh = (hsh << 29) | (hsh >> 35);
    hsh *= 0xBF58476D1CE4E5B9ull;
  }
  return static_cast<std::uint32_t>(hsh >> 20) & mask;
}

double pair_reach(double ha, double hb, double h0, double c) {
  return std::max(h0, 0.5 * c * (ha + hb));
}

/// Sorts a neighbour list's (distinct) indices ascending. They lie in a short range above the
/// particle's own (a few lattice layers), so a bitmap of that range, set and then read word by
/// word, is faster than std::sort (3-D, 300 listed pairs a particle: 19 % of a build was the
/// sort); where the range is long for the count, std::sort.
void sort_distinct(std::uint32_t* first, std::uint32_t* last, std::vector<std::uint64_t>& bits) {
  const std::size_t count = static_cast<std::size_t>(last - first);
  if (count < 2) return;
  const auto [low, high] = std::minmax_element(first, last);
  const std::uint32_t base = *low;
  const std::size_t words = (*high - base) / 64 + 1;
  if (words > 4 * count) {
    std::sort(first, last);
    return;
  }
  bits.assign(words, 0);
  for (const std::uint32_t* i = first; i != last; ++i)
    bits[(*i - base) / 64] |= std::uint64_t{1} << ((*i - base) % 64);
  // the search lists each pair once; were an index repeated, the bitmap would drop it
  std::size_t set = 0;
  for (std::size_t w = 0; w < words; ++w)
    set += static_cast<std::size_t>(__builtin_popcountll(bits[w]));
  if (set != count) {
    std::sort(first, last);
    return;
  }
  std::uint32_t* out = first;
  for (std::size_t w = 0; w < words; ++w)
    for (std::uint64_t word = bits[w]; word; word &= word - 1)
      *out++ = base + static_cast<std::uint32_t>(64 * w + __builtin_ctzll(word));
}

}  // namespace

template <int D>
void NeighborList<D>::build(const std::vector<Vec>& x, const std::vector<double>& h, double h0,
                            double c, double skin, double near) {
  const std::size_t n = x.size();
  c_ = c;
  skin_ = skin;
  near_ = near;
  ++builds_;
  x_build_ = x;
  h_build_ = h;
  // The grid's cells are sized for every particle but the few with the largest h: sized for the
  // largest, as they once were, the stray evaporated particles of a 3-D drop (h ~ 10 against
  // the bulk's 2.3) made each cell hold the whole drop, and a rebuild compared all N^2/2
  // pairs. Those few "wide" particles search as many cells as their own reach needs instead,
  // and every pair of a wide particle is listed from a wide particle's search alone.
  const double h_cut = wide_threshold(h);
  const double cell = std::max(h0, c * h_cut) + skin;
  const double inv_cell = 1.0 / cell;

  std::uint32_t table = 16;
  while (table < 2 * n) table <<= 1;
  const std::uint32_t mask = table - 1;
  bucket_of_.resize(n);
  bucket_start_.assign(table + 1, 0);
  sorted_.resize(n);
  for (std::size_t a = 0; a < n; ++a) {
    long long cc[D];
    for (int d = 0; d < D; ++d) cc[d] = static_cast<long long>(std::floor(x[a][d] * inv_cell));
    bucket_of_[a] = bucket_hash(cc, D, mask);
    ++bucket_start_[bucket_of_[a] + 1];
  }
  for (std::uint32_t b = 0; b < table; ++b) bucket_start_[b + 1] += bucket_start_[b];
  {
    std::vector<std::uint32_t>& fill = counts_;
    fill.assign(bucket_start_.begin(), bucket_start_.end() - 1);
    for (std::size_t a = 0; a < n; ++a) sorted_[fill[bucket_of_[a]]++] = static_cast<std::uint32_t>(a);
  }
  wide_.assign(n, 0);
  bool any_wide = false;
  for (std::size_t a = 0; a < n; ++a) any_wide |= (wide_[a] = h[a] > h_cut);
  list_wide_pairs(x, h, h0, c, skin, inv_cell, mask);

  const int max_threads = omp_get_max_threads();
  built_storage_ = storage_;
  const bool coded = storage_ == Storage::Coded;
  thread_indices_.resize(max_threads);
  thread_near_indices_.resize(max_threads);
  thread_units_.resize(max_threads);
  thread_near_units_.resize(max_threads);
  thread_sorted_.resize(max_threads);
  thread_flags_.resize(max_threads);
  thread_sort_bits_.resize(max_threads);
  std::size_t largest_bucket = 0;
  for (std::uint32_t b = 0; b < table; ++b)
    largest_bucket = std::max<std::size_t>(largest_bucket, bucket_start_[b + 1] - bucket_start_[b]);
  begin_.resize(n);
  count_.resize(n);
  near_begin_.resize(n);
  near_count_.resize(n);
  reach_end_.resize(n);
  const double near_reach_sq = near > 0.0 ? (near + skin) * (near + skin) : 0.0;
  constexpr int stencil = D == 2 ? 9 : 27;
  std::size_t listed = 0;
#pragma omp parallel num_threads(max_threads) reduction(+ : listed)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const std::size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    std::vector<std::int64_t>& candidate_flags = thread_flags_[t].value;
    candidate_flags.resize(largest_bucket);  // as wide as a double: 4 lanes in the test
    std::vector<std::uint64_t>& sort_bits = thread_sort_bits_[t].value;
    // visits every b > a within reach of a, in bucket order
    auto for_candidates = [&](std::size_t a, auto&& take) {
      long long base[D];
      for (int d = 0; d < D; ++d) base[d] = static_cast<long long>(std::floor(x[a][d] * inv_cell));
      std::uint32_t buckets[stencil];
      int nb = 0;
      for (int s = 0; s < stencil; ++s) {
        long long cc[D];
        int rem = s;
        for (int d = 0; d < D; ++d) {
          cc[d] = base[d] + (rem % 3) - 1;
          rem /= 3;
        }
        const std::uint32_t bk = bucket_hash(cc, D, mask);
        if (std::find(buckets, buckets + nb, bk) == buckets + nb) buckets[nb++] = bk;
      }
      const double* __restrict xs = reinterpret_cast<const double*>(x.data());
      const double* __restrict hs = h.data();
      const double ha = h[a];
      double xa[D];
      for (int d = 0; d < D; ++d) xa[d] = x[a][d];
      std::int64_t* __restrict within = candidate_flags.data();
      const std::uint32_t* const in_buckets = sorted_.data();
      for (int k = 0; k < nb; ++k) {
        const std::uint32_t* last = in_buckets + bucket_start_[buckets[k] + 1];
        // half list: each pair once, at its lower index (a bucket holds its particles in
        // ascending order)
        const std::uint32_t* __restrict first = std::upper_bound(
            in_buckets + bucket_start_[buckets[k]], last, static_cast<std::uint32_t>(a));
        const std::size_t m = static_cast<std::size_t>(last - first);
        // the distance test of the whole bucket in one vectorised loop, then the pairs in order
#pragma omp simd
        for (std::size_t i = 0; i < m; ++i) {
          const std::size_t b = first[i];
          double r2 = 0.0;
          for (int d = 0; d < D; ++d) {
            const double dd = xa[d] - xs[b * D + d];
            r2 = d == 0 ? dd * dd : r2 + dd * dd;
          }
          const double reach = pair_reach(ha, hs[b], h0, c) + skin;
          within[i] = r2 < reach * reach;
        }
        // a wide particle's pairs come from the wide particles' searches
        for (std::size_t i = 0; i < m; ++i)
          if (within[i] && !(any_wide && wide_[first[i]])) take(first[i]);
      }
    };
    // a's listed pairs: those of its own search (unless it is wide), then those found by wide
    // particles' searches (wide_pairs_, grouped by their lower index a)
    auto for_pairs = [&](std::size_t a, auto&& take) {
      if (!any_wide) return for_candidates(a, take);
      if (!wide_[a]) for_candidates(a, take);
      for (std::uint32_t k = wide_start_[a]; k < wide_start_[a + 1]; ++k) take(wide_pairs_[k]);
    };
    auto is_near = [&](std::size_t a, std::uint32_t b) {
      return (x[a] - x[b]).squaredNorm() < near_reach_sq;
    };
    // the buffers of the other storage are freed; those of this one keep their capacity
    // unless it is short
    auto fit = [](auto& v, std::size_t wanted) {
      if (v.capacity() < wanted) {
        std::decay_t<decltype(v)>().swap(v);
        v.reserve(wanted + wanted / 8);
      }
      v.resize(wanted);
    };
    auto free = [](auto& v) { std::decay_t<decltype(v)>().swap(v); };
    auto& indices = thread_indices_[t].value;
    auto& near_indices = thread_near_indices_[t].value;
    auto& units = thread_units_[t].value;
    auto& near_units = thread_near_units_[t].value;
    // The buffers never grow by doubling nor hold two copies: they are sized by a counting
    // pass, or the lists fit into the room kept from the last build.
    std::vector<std::uint32_t>& sorted = thread_sorted_[t].value;
    // a's listed neighbours sorted into `sorted`, followed by its near ones; returns how many
    // are listed (the rest are near)
    auto search_sorted = [&](std::size_t a) {
      sorted.clear();
      for_pairs(a, [&](std::uint32_t b) { sorted.push_back(b); });
      sort_distinct(sorted.data(), sorted.data() + sorted.size(), sort_bits);
      const std::size_t all = sorted.size();
      reach_end_[a] = all ? sorted[all - 1] + 1 : static_cast<std::uint32_t>(a + 1);
      for (std::size_t k = 0; k < all; ++k)
        if (is_near(a, sorted[k])) sorted.push_back(sorted[k]);
      count_[a] = static_cast<std::uint32_t>(all);
      near_count_[a] = static_cast<std::uint32_t>(sorted.size() - all);
      return all;
    };
    // A rebuild searches once a particle and appends each list to the buffers kept from the
    // last build; where they have no room for this build's lists, it stops and the counting
    // pass below sizes them exactly (so that they never hold an old and a new copy at once).
    auto lists_in_kept_room = [&]() {
      if (indices.capacity() == 0 || near_indices.capacity() == 0) return false;
      indices.clear();
      near_indices.clear();
      std::size_t mine = 0;
      for (std::size_t a = lo; a < hi; ++a) {
        const std::size_t all = search_sorted(a), near_ones = sorted.size() - all;
        if (indices.size() + all > indices.capacity() ||
            near_indices.size() + near_ones > near_indices.capacity())
          return false;
        indices.insert(indices.end(), sorted.data(), sorted.data() + all);
        near_indices.insert(near_indices.end(), sorted.data() + all,
                            sorted.data() + all + near_ones);
        mine += all;
      }
      const std::uint32_t* next = indices.data();
      const std::uint32_t* near_next = near_indices.data();
      for (std::size_t a = lo; a < hi; ++a) {
        begin_[a] = next;
        next += count_[a];
        near_begin_[a] = near_next;
        near_next += near_count_[a];
      }
      listed += mine;
      return true;
    };
    // the first build, or a rebuild with more pairs than the kept room: a counting pass
    auto lists_sized_by_counting = [&]() {
      std::size_t size = 0;
      for (std::size_t a = lo; a < hi; ++a) {
        std::uint32_t all = 0;
        for_pairs(a, [&](std::uint32_t) { ++all; });
        count_[a] = all;
        size += all;
      }
      listed += size;
      fit(indices, size);
      std::uint32_t* next = indices.data();
      std::size_t near_size = 0;
      for (std::size_t a = lo; a < hi; ++a) {
        begin_[a] = next;
        const std::size_t all = search_sorted(a);
        next = std::copy(sorted.data(), sorted.data() + all, next);
        near_size += near_count_[a];
      }
      fit(near_indices, near_size);
      std::uint32_t* near_next = near_indices.data();
      for (std::size_t a = lo; a < hi; ++a) {
        near_begin_[a] = near_next;
        const auto* first = static_cast<const std::uint32_t*>(begin_[a]);
        near_next = std::copy_if(first, first + count_[a], near_next,
                                 [&](std::uint32_t b) { return is_near(a, b); });
      }
    };
    if (!coded) {
      units.clear();
      near_units.clear();
      if (!lists_in_kept_room()) lists_sized_by_counting();
    } else {
      // coded: one pass; each list is sorted and coded into this thread's blocks (UnitArena)
      free(indices);
      free(near_indices);
      units.restart();
      near_units.restart();
      for (std::size_t a = lo; a < hi; ++a) {
        const std::size_t all = search_sorted(a);
        const std::size_t near_ones = sorted.size() - all;
        listed += all;
        auto code = [&](UnitArena& arena, const std::uint32_t* b, std::size_t count,
                        std::uint32_t& counted) -> const void* {
          if (count == 0) return nullptr;
          std::uint16_t* start = arena.room(3 * count);  // at most 3 units a neighbour
          const Coded coded_list = encode_gaps(a, b, count, start);
          arena.commit(static_cast<std::size_t>(coded_list.end - start));
          if (coded_list.runs_or_escapes) counted |= irregular_bit;
          return start;
        };
        begin_[a] = code(units, sorted.data(), all, count_[a]);
        near_begin_[a] = code(near_units, sorted.data() + all, near_ones, near_count_[a]);
      }
      units.release_unused();
      near_units.release_unused();
    }
  }
  pairs_ = listed;
  cumulative_.resize(n + 1);
  cumulative_[0] = 0;
  for (std::size_t a = 0; a < n; ++a) cumulative_[a + 1] = cumulative_[a] + count(a);
  // the particles each thread's share of first particles writes to, for max_threads threads
  window_threads_ = max_threads;
  window_lo_.resize(max_threads);
  window_end_.resize(max_threads);
  for (int t = 0; t < max_threads; ++t) {
    const ThreadRange r = balanced_range(t, max_threads);
    std::size_t end = r.hi;
    for (std::size_t a = r.lo; a < r.hi; ++a) end = std::max<std::size_t>(end, reach_end_[a]);
    window_lo_[t] = r.lo;
    window_end_[t] = end;
  }
}

namespace {
/// How many of b[k, n) follow b[k - 1] without a gap.
inline std::size_t run_after(const std::uint32_t* b, std::size_t k, std::size_t n) {
  std::size_t m = 0;
  while (k + m < n && b[k + m] == b[k - 1] + m + 1) ++m;
  return m;
}
}  // namespace

template <int D>
std::size_t NeighborList<D>::coded_units(std::size_t a, const std::uint32_t* b, std::size_t n) {
  std::vector<std::uint16_t> units(3 * n);  // at most 3 units a neighbour
  return static_cast<std::size_t>(encode_gaps(a, b, n, units.data()).end - units.data());
}

template <int D>
typename NeighborList<D>::Coded NeighborList<D>::encode_gaps(std::size_t a, const std::uint32_t* b,
                                                             std::size_t n, std::uint16_t* out) {
  bool irregular = false;
  std::uint32_t previous = static_cast<std::uint32_t>(a);
  for (std::size_t k = 0; k < n;) {
    const std::uint32_t gap = b[k] - previous;  // >= 1: sorted, distinct, above a
    if (gap <= kMaxGap) {
      *out++ = static_cast<std::uint16_t>(gap);
    } else {
      *out++ = 0;
      *out++ = static_cast<std::uint16_t>(gap >> 16);
      *out++ = static_cast<std::uint16_t>(gap & 0xFFFFu);
      irregular = true;
    }
    previous = b[k++];
    std::size_t run = run_after(b, k, n);
    if (run < 2) continue;
    irregular = true;
    k += run;
    previous = b[k - 1];
    while (run > 0) {
      const std::size_t piece = std::min<std::size_t>(run, kMaxRun);
      *out++ = static_cast<std::uint16_t>(kRunBit | piece);
      run -= piece;
    }
  }
  return {out, irregular};
}

template <int D>
std::vector<std::uint32_t> NeighborList<D>::neighbor_vector(std::size_t a) const {
  std::vector<std::uint32_t> buffer(count(a));
  const std::uint32_t* b = neighbors(a, buffer.data());
  return {b, b + count(a)};
}

template <int D>
std::vector<std::uint32_t> NeighborList<D>::near_neighbor_vector(std::size_t a) const {
  std::vector<std::uint32_t> buffer(near_count(a));
  const std::uint32_t* b = near_neighbors(a, buffer.data());
  return {b, b + near_count(a)};
}

template <int D>
std::size_t NeighborList<D>::bytes() const {
  std::size_t total = 0;
  auto add = [&](const auto& buffers) {
    for (const auto& v : buffers) total += v.value.capacity() * sizeof(v.value[0]);
  };
  add(thread_indices_);
  add(thread_near_indices_);
  for (const auto& arena : thread_units_) total += arena.value.bytes();
  for (const auto& arena : thread_near_units_) total += arena.value.bytes();
  return total;
}

template <int D>
double NeighborList<D>::wide_threshold(const std::vector<double>& h) {
  const std::size_t n = h.size();
  const std::size_t wide = std::min<std::size_t>(n > 0 ? n - 1 : 0, std::max<std::size_t>(8, n / 1000));
  if (n == 0) return 0.0;
  h_scratch_.assign(h.begin(), h.end());
  // the (wide + 1)-th largest h: at most `wide` particles lie above it
  auto kth = h_scratch_.begin() + static_cast<std::ptrdiff_t>(n - 1 - wide);
  std::nth_element(h_scratch_.begin(), kth, h_scratch_.end());
  const double h_max = *std::max_element(kth, h_scratch_.end());
  // no wide particles unless they would make the cells much larger (a surface layer's spread
  // of h is better served by one grid: its wide searches cost more than they save)
  return h_max > 1.5 * *kth ? *kth : h_max;
}

template <int D>
void NeighborList<D>::list_wide_pairs(const std::vector<Vec>& x, const std::vector<double>& h,
                                      double h0, double c, double skin, double inv_cell,
                                      std::uint32_t mask) {
  const std::size_t n = x.size();
  // (lower index, higher index) of every pair in reach that a wide particle's search finds:
  // wide B takes every non-wide b, and the wide b with a smaller h (equal h: a higher index),
  // whose pair reach max(h0, c (h_B + h_b)/2) + skin is then within its own max(h0, c h_B) + skin
  auto& found = wide_found_;
  auto& buckets = wide_buckets_;
  found.clear();
  for (std::size_t B = 0; B < n; ++B) {
    if (!wide_[B]) continue;
    const double own_reach = std::max(h0, c * h[B]) + skin;
    const long long layers = static_cast<long long>(std::ceil(own_reach * inv_cell));
    long long base[D];
    for (int d = 0; d < D; ++d) base[d] = static_cast<long long>(std::floor(x[B][d] * inv_cell));
    buckets.clear();
    const long long side = 2 * layers + 1;
    double cells_wanted = 1.0;
    for (int d = 0; d < D; ++d) cells_wanted *= static_cast<double>(side);
    // a reach wider than the grid has buckets: visit every bucket once instead of hashing
    // (2 layers + 1)^D cells (an h 10^3 times the rest would ask for 10^10 of them in 3-D)
    const long long cells = cells_wanted > static_cast<double>(mask) ? 0 : static_cast<long long>(cells_wanted);
    if (cells == 0)
      for (std::uint32_t bk = 0; bk <= mask; ++bk) buckets.push_back(bk);
    for (long long s = 0; s < cells; ++s) {
      long long cc[D];
      long long rem = s;
      for (int d = 0; d < D; ++d) {
        cc[d] = base[d] + (rem % side) - layers;
        rem /= side;
      }
      buckets.push_back(bucket_hash(cc, D, mask));
    }
    std::sort(buckets.begin(), buckets.end());
    buckets.erase(std::unique(buckets.begin(), buckets.end()), buckets.end());
    for (std::uint32_t bk : buckets)
      for (std::uint32_t i = bucket_start_[bk]; i < bucket_start_[bk + 1]; ++i) {
        const std::uint32_t b = sorted_[i];
        if (b == B) continue;
        if (wide_[b] && !(h[b] < h[B] || (h[b] == h[B] && b > B))) continue;
        const double reach = pair_reach(h[B], h[b], h0, c) + skin;
        if ((x[B] - x[b]).squaredNorm() < reach * reach)
          found.emplace_back(std::min<std::uint32_t>(B, b), std::max<std::uint32_t>(B, b));
      }
  }
  // grouped by the lower index (counting sort)
  wide_start_.assign(n + 1, 0);
  for (const auto& pr : found) ++wide_start_[pr.first + 1];
  for (std::size_t a = 0; a < n; ++a) wide_start_[a + 1] += wide_start_[a];
  wide_pairs_.resize(found.size());
  counts_.assign(wide_start_.begin(), wide_start_.end() - 1);
  for (const auto& pr : found) wide_pairs_[counts_[pr.first]++] = pr.second;
}

template <int D>
ThreadRange NeighborList<D>::balanced_range(int t, int nt) const {
  const std::size_t n = count_.size();
  auto boundary = [&](int k) -> std::size_t {
    if (k <= 0) return 0;
    if (k >= nt) return n;
    const std::uint64_t target = cumulative_[n] * static_cast<std::uint64_t>(k) / nt;
    return std::lower_bound(cumulative_.begin(), cumulative_.end(), target) - cumulative_.begin();
  };
  ThreadRange r(n, t, nt);
  r.lo = std::min(boundary(t), n);
  r.hi = std::min(boundary(t + 1), n);
  return r;
}

template <int D>
bool NeighborList<D>::still_valid(const std::vector<Vec>& x, const std::vector<double>* h) const {
  if (x_build_.size() != x.size()) return false;
  const double limit = 0.5 * skin_;
  const std::size_t n = x.size();
  auto within_limit = [&](std::size_t a) {
    double used = (x[a] - x_build_[a]).norm();
    if (h) used += 0.5 * c_ * std::max(0.0, (*h)[a] - h_build_[a]);
    return used < limit;
  };
  if (in_this_thread(n, LoopCost::few_operations)) {
    for (std::size_t a = 0; a < n; ++a)
      if (!within_limit(a)) return false;
    return true;
  }
  int bad = 0;
#pragma omp parallel for reduction(| : bad) schedule(static)
  for (std::size_t a = 0; a < n; ++a) bad |= !within_limit(a);
  return !bad;
}

template <int D>
std::vector<std::vector<std::uint32_t>> brute_force_neighbors(
    const std::vector<Eigen::Matrix<double, D, 1>>& x, const std::vector<double>& h, double h0,
    double c, double skin) {
  std::vector<std::vector<std::uint32_t>> out(x.size());
  for (std::size_t a = 0; a < x.size(); ++a)
    for (std::size_t b = a + 1; b < x.size(); ++b) {
      const double reach = pair_reach(h[a], h[b], h0, c) + skin;
      if ((x[a] - x[b]).squaredNorm() < reach * reach)
        out[a].push_back(static_cast<std::uint32_t>(b));
    }
  return out;
}

template class NeighborList<2>;
template class NeighborList<3>;
template std::vector<std::vector<std::uint32_t>> brute_force_neighbors<2>(
    const std::vector<Eigen::Matrix<double, 2, 1>>&, const std::vector<double>&, double, double,
    double);
template std::vector<std::vector<std::uint32_t>> brute_force_neighbors<3>(
    const std::vector<Eigen::Matrix<double, 3, 1>>&, const std::vector<double>&, double, double,
    double);

}  // namespace sphdrop
