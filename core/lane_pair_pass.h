// Neighbour passes four pairs at a time. A first particle's neighbours are sorted by index,
// and particles that lie near each other mostly have nearby indices (a lattice's order, kept
// as a drop forms): in the paper's run a particle's 44 listed neighbours come in about 7 runs
// of consecutive indices, 6.6 on average, the same at step 60,000 as at the start
// (bench/experiments/neighbor_runs.cpp). Up to four consecutive neighbours b0 .. b0 + 3 of a
// run (a chunk) are one SIMD vector of each per-particle array (x, h and m from padded copies,
// LaneArrays, in the density, pilot and chunk passes; velocities with a shuffle), and, with each
// thread's sums stored by field (PairAccumulator::accumulate_fields), their four sums are one
// vector read, added and written: no gather and no scatter. So the kernels and the terms of a pass run over chunks,
// lanes past a run's end or outside the range masked to zero. The density pass takes each chunk
// in turn: its geometry, then (when a pair is within H_ab) its cohesive kernel, terms and sums.
//
// The same pairs as neighbor_pass (pair_loop.h) and the same kernel arithmetic, so the recorded
// pairs within h_ab (stored or marked) with their F and dW/dh are the same as there, and b's
// sums take the same contributions in the same order (the last bits can differ where GCC fused
// a multiply and an add in one pass and not in the other). a's own sums are kept in four lanes,
// lane i for the b with b mod 4 = i: each lane adds its pairs in index order, so the sums do
// not depend on how the list was cut into chunks, which depends on the listed pairs beyond the
// range, which change at each rebuild (on one thread results do not depend on when the list was
// rebuilt). The four lanes are added at the end, so a's sums differ from neighbor_pass's in the
// last bits. Lanes outside the pairs have w = F = dW/dh = 0 and contribute +-0 to every term
// (each is proportional to one of them). A term runs here when it has a lane form:
// `template <class R> using OutOf` (its Out with R = Lanes) and an operator() templated on the
// sample (PairSample or LanePairSample).
#pragma once

#include "core/lanes.h"
#include "core/pair_loop.h"


#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <tuple>
#include <type_traits>

namespace sphdrop {

/// The positions (by component), smoothing lengths and masses that the density, pilot and chunk
/// passes read four at a time, copied into arrays padded with copies of the last particle, so
/// that the four lanes at any b0 < n are one unaligned load each: no shuffles of interleaved
/// components, no test of the array's end (load_lanes). In a hand-written density pass, reading them as
/// load_lanes does cost a third of its time (bench/experiments/avx512_density.cpp). The same
/// for the velocities gained nothing.
template <int D>
struct LaneArrays {
  using Vec = Eigen::Matrix<double, D, 1>;
  std::size_t n = 0;
  std::vector<double> x[D], h, m;

  void set_positions_and_masses(const std::vector<Vec>& xs, const std::vector<double>& ms) {
    n = xs.size();
    for (int d = 0; d < D; ++d) copy_component(xs, d, x[d]);
    copy(ms, m);
  }
  void set_smoothing_lengths(const std::vector<double>& hs) { copy(hs, h); }
  /// Whether x and m are set, padded (and h, if `with_h`), for the n particles they were set from.
  bool holds_copies(bool with_h) const {
    bool held = m.size() == padded() && (!with_h || h.size() == padded());
    for (int d = 0; d < D; ++d) held = held && x[d].size() == padded();
    return held;
  }

 private:
  std::size_t padded() const { return n + 4; }
  void copy(const std::vector<double>& from, std::vector<double>& to) const {
    to.resize(padded());
    std::copy(from.begin(), from.begin() + static_cast<std::ptrdiff_t>(n), to.begin());
    std::fill(to.begin() + static_cast<std::ptrdiff_t>(n), to.end(), n ? from[n - 1] : 0.0);
  }
  void copy_component(const std::vector<Vec>& from, int d, std::vector<double>& to) const {
    to.resize(padded());
    for (std::size_t a = 0; a < n; ++a) to[a] = from[a][d];
    for (std::size_t a = n; a < padded(); ++a) to[a] = n ? from[n - 1][d] : 0.0;
  }
};

/// Four pairs (a, b0 + i), i < 4, as the lane form of a term sees them (see PairSample); lanes
/// outside the pass's pairs have w = F = dW/dh = 0.
template <int D>
struct LanePairSample {
  std::uint32_t a, b0;
  std::size_t n;  // particles: lanes from n on read particle n - 1
  Lanes ma, mb;
  Lanes dx[D];
  Lanes r, w, F, dWdh;
};

/// A chunk of pairs recorded by lane_pilot_pass for a later pass over the same pairs four at a
/// time (lane_listed_chunk_pass): the first particle a, the chunk's first neighbour b0, and F of
/// the pairs (a, b0 + i), zero in the lanes outside the recorded range (so that they contribute
/// +-0, as in the pass itself). Only chunks with a pair in range are recorded.
struct ListedChunk {
  std::uint32_t a, b0;
  double factor[4];
};
/// Per thread, the chunks of its first particles, in the order of the pass.
using ChunkLists = std::vector<PerThread<RecordVector<ListedChunk>>>;

namespace detail {
/// f[b0 + i][d] of an array of D-vectors, for the four lanes (clamped to particle n - 1).
template <int D>
inline void load_lanes(const double* f, std::size_t b0, std::size_t n, Lanes out[D]) {
  if (b0 + 4 <= n) {
    const double* p = f + D * b0;
    if constexpr (D == 2) {  // x0 y0 x1 y1 | x2 y2 x3 y3
      const Lanes::Reals lo = Lanes::load(p).v, hi = Lanes::load(p + 4).v;
      out[0] = Lanes(__builtin_shufflevector(lo, hi, 0, 2, 4, 6));
      out[1] = Lanes(__builtin_shufflevector(lo, hi, 1, 3, 5, 7));
    } else {
      for (int d = 0; d < D; ++d)
        out[d] = Lanes::of(p[d], p[D + d], p[2 * D + d], p[3 * D + d]);
    }
    return;
  }
  auto at = [&](std::size_t i) { return f + D * std::min(b0 + i, n - 1); };
  for (int d = 0; d < D; ++d) out[d] = Lanes::of(at(0)[d], at(1)[d], at(2)[d], at(3)[d]);
}
inline Lanes load_lanes(const double* f, std::size_t b0, std::size_t n) {
  if (b0 + 4 <= n) return Lanes::load(f + b0);
  auto at = [&](std::size_t i) { return f[std::min(b0 + i, n - 1)]; };
  return Lanes::of(at(0), at(1), at(2), at(3));
}

template <class T>
struct LanesOf {};
template <template <class> class T>
struct LanesOf<T<double>> {
  using type = T<Lanes>;
};
template <template <int, class> class T, int D>
struct LanesOf<T<D, double>> {
  using type = T<D, Lanes>;
};
template <class... Outs>
struct LanesOf<PassOutputs<Outs...>> {
  using type = PassOutputs<typename LanesOf<Outs>::type...>;
};
template <class... Outs>  // no padding: the sums are stored by field
struct LanesOf<PaddedPassOutputs<Outs...>> {
  using type = PassOutputs<typename LanesOf<Outs>::type...>;
};

/// The pass output without padding: the lane passes keep their sums by field, where padding
/// would only be one more field to zero and to add up.
template <class Out>
struct Unpadded {
  using type = Out;
};
template <class... Outs>
struct Unpadded<PaddedPassOutputs<Outs...>> {
  using type = PassOutputs<Outs...>;
};

template <class T, class = void>
struct has_lane_form : std::false_type {};
template <class T>
struct has_lane_form<T, std::void_t<typename T::template OutOf<Lanes>>> : std::true_type {};
template <class T, class = void>
struct has_lanes_of : std::false_type {};
template <class T>
struct has_lanes_of<T, std::void_t<typename LanesOf<T>::type>> : std::true_type {};

/// Inlined by force, with the terms: left to GCC, grad_h's density pass (the largest) called
/// it, or its cohesive force, out of line and took 1.9 times as long.
template <PairRange R, class LaneOut, int D, class... Terms>
[[gnu::always_inline]] inline void apply_lane_terms(const LanePairSample<D>& s, LaneOut& oa,
                                                    LaneOut& ob, const Terms&... terms) {
  (
      [&]() __attribute__((always_inline)) {
        if constexpr (Terms::range == R) {
          using O = typename Terms::template OutOf<Lanes>;
          terms(s, static_cast<O&>(oa), static_cast<O&>(ob));
        }
      }(),
      ...);
}

/// The sample's b0, m_b and x_a - x_b for the chunk at b0 (xs: the positions, xa: a's);
/// returns r^2.
template <int D>
inline Lanes set_offsets(LanePairSample<D>& s, const double* xs, const double* xa,
                         const double* ms, std::uint32_t b0) {
  s.b0 = b0;
  Lanes xb[D];
  load_lanes<D>(xs, b0, s.n, xb);
  s.mb = load_lanes(ms, b0, s.n);
  for (int d = 0; d < D; ++d) s.dx[d] = xa[d] - xb[d];
  Lanes r2 = s.dx[0] * s.dx[0];
  for (int d = 1; d < D; ++d) r2 = r2 + s.dx[d] * s.dx[d];
  return r2;
}
/// Raw pointers to a LaneArrays' copies, taken once in a pass (its loops then read them from
/// registers).
template <int D>
struct LanePointers {
  const double* x[D];
  const double* h;
  const double* m;
  explicit LanePointers(const LaneArrays<D>& copies) : h(copies.h.data()), m(copies.m.data()) {
    for (int d = 0; d < D; ++d) x[d] = copies.x[d].data();
  }
};
/// The same from the padded copies (the same values: the padding repeats particle n - 1).
template <int D>
inline Lanes set_offsets(LanePairSample<D>& s, const LanePointers<D>& copies, const double* xa,
                         std::uint32_t b0) {
  s.b0 = b0;
  s.mb = Lanes::load(copies.m + b0);
  for (int d = 0; d < D; ++d) s.dx[d] = xa[d] - Lanes::load(copies.x[d] + b0);
  Lanes r2 = s.dx[0] * s.dx[0];
  for (int d = 1; d < D; ++d) r2 = r2 + s.dx[d] * s.dx[d];
  return r2;
}
/// The copies a pass reads: the geometry's (which must be of its particles: the loads trust
/// their length), or `own` filled from it.
template <int D>
inline const LaneArrays<D>& lane_arrays(const PairGeometry<D>& geo, LaneArrays<D>& own) {
  if (geo.lanes) {
    if (geo.lanes->n != geo.x.size() || !geo.lanes->holds_copies(false))
      throw std::logic_error("lane pass: the copies are not of these particles");
    return *geo.lanes;
  }
  own.set_positions_and_masses(geo.x, geo.m);
  own.set_smoothing_lengths(geo.h);
  return own;
}

/// The sample's w, F and, when asked, dW/dh of the kernel at 1/h = inv_h, zero outside `within`.
template <class Kernel, bool with_dWdh, int D>
inline void set_kernel(LanePairSample<D>& s, Lanes r2, Lanes inv_h, LaneMask within) {
  const auto k = Kernel::value_and_factor_inv(s.r, inv_h);
  s.w = masked(k.value, within);
  s.F = masked(k.factor, within);
  if constexpr (with_dWdh)
    s.dWdh = masked(h_derivative_from_scaling<D>(k.value, k.factor, r2, inv_h), within);
}

/// chunk(j, b0, lanes) for each chunk of a sorted neighbour list nb[0, count): the entries
/// nb[j, j + lanes) = b0, b0 + 1, ..., lanes <= 4, each run cut from its start.
template <class Chunk>
inline void for_each_chunk(const std::uint32_t* nb, std::size_t count, Chunk&& chunk) {
  for (std::size_t j = 0, lanes = 0; j < count; j += lanes) {
    const std::uint32_t b0 = nb[j];
    lanes = 1;  // lane i is in the chunk when nb[j + i] = b0 + i (then so are those before it)
    for (std::uint32_t i = 1; i < 4; ++i)
      lanes += (j + i < count) & (nb[std::min(j + i, count - 1)] == b0 + i);
    chunk(j, b0, static_cast<int>(lanes));
  }
}

/// Adds a chunk's terms: a's (lane i for b0 + i) into a's sums by b mod 4, b's into the
/// thread's sums by field at b0 .. b0 + 3.
template <std::size_t width>
inline void add_chunk(const Lanes* terms_a, const Lanes* terms_b, std::uint32_t b0,
                      Lanes* sums_a, double* __restrict sums, std::size_t stride) {
  for (std::size_t w = 0; w < width; ++w) sums_a[w] += rotated(terms_a[w], b0 & 3);
  for (std::size_t w = 0; w < width; ++w) {
    double* at = sums + w * stride + b0;
    (Lanes::load(at) + terms_b[w]).store(at);
  }
}

/// The chunk's pairs (a, b0 + i, F_i) for the lanes i set in `bits`, written at recorded[0, k)
/// with k = popcount(bits), returned: one 16-byte store a lane, in lane order, each at the
/// number of set lanes before it, so that a lane not set is written over by the next (recorded
/// has room for four).
inline unsigned record_chunk(ListedPair* recorded, std::uint32_t a, std::uint32_t b0, Lanes F,
                             unsigned bits) {
  static_assert(sizeof(ListedPair) == 16 && offsetof(ListedPair, factor) == 8,
                "a ListedPair is (a, b) in 8 bytes, then F");
#if defined(__AVX2__)
  // (b << 32) | a: a in the low 4 bytes, b in the next 4 (x86 is little-endian)
  const __m256i b = _mm256_add_epi64(_mm256_set1_epi64x(b0), _mm256_set_epi64x(3, 2, 1, 0));
  const __m256d ab = _mm256_castsi256_pd(_mm256_or_si256(_mm256_slli_epi64(b, 32),
                                                         _mm256_set1_epi64x(a)));
  const __m256d f = reinterpret_cast<__m256d>(F.v);
  const __m256d even = _mm256_unpacklo_pd(ab, f), odd = _mm256_unpackhi_pd(ab, f);
  double* const at = reinterpret_cast<double*>(recorded);
  unsigned k = 0;
  _mm_storeu_pd(at + 2 * k, _mm256_castpd256_pd128(even));  // lane 0
  k += bits & 1u;
  _mm_storeu_pd(at + 2 * k, _mm256_castpd256_pd128(odd));  // lane 1
  k += (bits >> 1) & 1u;
  _mm_storeu_pd(at + 2 * k, _mm256_extractf128_pd(even, 1));  // lane 2
  k += (bits >> 2) & 1u;
  _mm_storeu_pd(at + 2 * k, _mm256_extractf128_pd(odd, 1));  // lane 3
  return k + ((bits >> 3) & 1u);
#else
  unsigned k = 0;
  for (int i = 0; i < Lanes::width; ++i) {
    recorded[k] = {a, b0 + static_cast<std::uint32_t>(i), F[i]};
    k += (bits >> i) & 1u;
  }
  return k;
#endif
}

/// Adds a's four lanes into its field sums.
template <std::size_t width>
inline void add_first(const Lanes* sums_a, std::size_t a, double* __restrict sums,
                      std::size_t stride) {
  for (std::size_t w = 0; w < width; ++w) sums[w * stride + a] += sum(sums_a[w]);
}

/// The slots of one chunk in the density pass (chunk_geometry): x_a - x_b, m_b, r^2, r, 1/H_ab,
/// the in_h mask, and the cohesive kernel's w, F and dW/dh at H_ab.
template <int D>
struct ChunkSlots {
  static constexpr std::size_t mb = D, r2 = D + 1, r = D + 2, inv_H = D + 3, in_h = D + 4,
                               w = D + 5, F = D + 6, dWdh = D + 7, count = D + 8;
};

/// The density pass's geometry for the chunk b0 .. b0 + lanes - 1 of first particle a (at xa
/// with h_a = ha): its slots g (ChunkSlots), the cohesive kernel when `cohesive` (zero outside
/// r < H_ab = c h_ab, with dW/dh when `cohesive_dWdh`). Returns the number of pairs within H_ab;
/// when there are none, the slots are not written (nothing of the chunk is used).
template <class Kernel, bool cohesive, bool cohesive_dWdh, int D>
inline unsigned chunk_geometry(Lanes* g, const LanePointers<D>& copies, const double* xa,
                               double ha, double c, std::uint32_t b0, int lanes) {
  using Slot = ChunkSlots<D>;
  LanePairSample<D> k;  // reads only the copies: its n is not used
  const Lanes r2 = set_offsets(k, copies, xa, b0);
  const Lanes hb = Lanes::load(copies.h + b0);
  const Lanes hab = 0.5 * (ha + hb);
  const Lanes Hab = c * hab;
  const LaneMask in_H = (r2 < Hab * Hab) & LaneMask::first(lanes);
  const unsigned in_H_bits = in_H.to_bits();
  if (!in_H_bits) return 0;  // nothing of this chunk is used: no square root, no division
  k.r = sqrt(r2);
  const Lanes inv_H = 1.0 / Hab;
  const LaneMask in_h = cohesive ? in_H & (k.r < hab) : in_H;
  for (int d = 0; d < D; ++d) g[d] = k.dx[d];
  g[Slot::mb] = k.mb;
  g[Slot::r2] = r2;
  g[Slot::r] = k.r;
  g[Slot::inv_H] = inv_H;
  g[Slot::in_h] = Lanes(reinterpret_cast<Lanes::Reals>(in_h.bits));
  if constexpr (cohesive) {
    set_kernel<Kernel, cohesive_dWdh>(k, r2, inv_H, in_H);
    g[Slot::w] = k.w;
    g[Slot::F] = k.F;
    if constexpr (cohesive_dWdh) g[Slot::dWdh] = k.dWdh;
  }
  return static_cast<unsigned>(__builtin_popcount(in_H_bits));
}
}  // namespace detail

/// A per-particle scalar f of a (broadcast) and of the four b.
template <int D>
inline Lanes of_a(const double* f, const LanePairSample<D>& s) { return f[s.a]; }
template <int D>
inline Lanes of_b(const double* f, const LanePairSample<D>& s) {
  return detail::load_lanes(f, s.b0, s.n);
}

/// (f_b - f_a) . (x_a - x_b) for the four pairs.
template <int D>
inline Lanes difference_dot(const Eigen::Matrix<double, D, 1>* f, const LanePairSample<D>& s) {
  Lanes fb[D];
  detail::load_lanes<D>(f->data(), s.b0, s.n, fb);
  const double* fa = f[s.a].data();
  Lanes dot = (fb[0] - fa[0]) * s.dx[0];
  for (int d = 1; d < D; ++d) dot = dot + (fb[d] - fa[d]) * s.dx[d];
  return dot;
}

/// Whether lane_neighbor_pass can run a pass with output Out and these terms: each has a lane
/// form and none is a Pilot term (lane_pilot_pass).
template <class Out, class... Terms>
constexpr bool lane_pass_available =
    detail::has_lanes_of<Out>::value && (detail::has_lane_form<Terms>::value && ...) &&
    !detail::any_in_range<PairRange::Pilot, Terms...>;
/// Whether lane_pilot_pass can: Pilot terms with a lane form.
template <class Out, class... Terms>
constexpr bool lane_pilot_available =
    detail::has_lanes_of<Out>::value &&
    ((detail::has_lane_form<Terms>::value && Terms::range == PairRange::Pilot) && ...);

/// neighbor_pass (pair_loop.h) for Cohesive and Smoothing terms with H_ab = c h_ab (not a fixed
/// length), recording the pairs within h_ab as pairs (with dW/dh if asked) or marks, four pairs
/// at a time (see above). finish gets the sums as Out without its padding (PaddedPassOutputs).
template <class Kernel, class Out, int D, class Record, class Finish, class... Terms>
PassCounts lane_neighbor_pass(PairAccumulator& acc, const NeighborList<D>& list,
                              const PairGeometry<D>& geo, Record record, Finish&& finish,
                              const Terms&... terms) {
  static_assert(lane_pass_available<Out, Terms...>, "every term has a lane form");
  constexpr bool cohesive = detail::any_in_range<PairRange::Cohesive, Terms...>;
  constexpr bool cohesive_dWdh = detail::h_derivative_in_range<PairRange::Cohesive, Terms...>;
  using LaneOut = typename detail::LanesOf<Out>::type;
  constexpr std::size_t width = sizeof(LaneOut) / sizeof(Lanes);  // Out's fields, no padding
  static_assert(width * sizeof(double) <= sizeof(Out), "the lane form of every field");
  if (geo.cohesive.fixed()) throw std::logic_error("lane_neighbor_pass: a fixed cohesion length");
  const std::size_t n = geo.x.size();
  LaneArrays<D> own;
  const LaneArrays<D>& arrays = detail::lane_arrays(geo, own);
  if (!arrays.holds_copies(true)) throw std::logic_error("lane_neighbor_pass: no copies of h");
  PairLists* const record_pairs = detail::recorded_pairs(record);
  ScalarLists* const record_h_derivatives = detail::recorded_h_derivatives(record);
  PairMarks* const record_marks = detail::recorded_marks(record);
  detail::prepare(record_pairs, omp_get_max_threads());
  detail::prepare(record_h_derivatives, omp_get_max_threads());
  detail::prepare(record_marks, omp_get_max_threads());
  std::size_t in_range = 0, recorded_pairs = 0;
  // whether dW/dh is recorded is decided once per pass: with the test inside the chunk loop
  // GCC stopped inlining the terms and the loads into it (the pass twice as slow)
  auto visit = [&](auto recording_dWdh) {
  constexpr bool smoothing_dWdh =
      detail::h_derivative_in_range<PairRange::Smoothing, Terms...> ||
      decltype(recording_dWdh)::value;
  acc.accumulate_fields<typename detail::Unpadded<Out>::type>(
      n,
      [&](int t, int nt, double* fields, std::size_t stride) __attribute__((always_inline)) {
        RecordVector<ListedPair>* shorts =
            record_pairs ? &(*record_pairs)[t].value : nullptr;
        RecordVector<double>* dwdh =
            record_h_derivatives ? &(*record_h_derivatives)[t].value : nullptr;
        RecordVector<std::uint64_t>* marks =
            record_marks ? &(*record_marks)[t].value : nullptr;
        const ThreadRange range = list.balanced_range(t, nt);
        const double c = cohesive ? geo.cohesive.c : 1.0;
        detail::reserve_records(list, range, geo.cohesive, shorts, dwdh, marks);
        const double* xs = reinterpret_cast<const double*>(geo.x.data());
        const double* hs = geo.h.data();
        const double* ms = geo.m.data();
        const detail::LanePointers<D> copied(arrays);
        PairBlock& block = acc.block(t);
        std::size_t mine = 0, mine_recorded = 0;
        // the terms copied here: the stores to the sums cannot change them, so their members
        // stay in registers
        const std::tuple<Terms...> local_terms{terms...};
        std::apply(
            [&](const auto&... copies) {
              LanePairSample<D> s;
              s.n = n;
              s.w = s.F = s.dWdh = 0.0;
              for (std::size_t a = range.lo; a < range.hi; ++a) {
                const std::size_t count = list.count(a);
                block.fit(count, D);
                const std::uint32_t* __restrict nb = list.neighbors(a, block.neighbors());
                s.a = static_cast<std::uint32_t>(a);
                s.ma = ms[a];
                const double ha = hs[a];
                const double* xa = xs + D * a;
                ListedPair* recorded = shorts ? detail::extend(*shorts, count + 3) : nullptr;
                double* recorded_dWdh = dwdh ? detail::extend(*dwdh, count + 3) : nullptr;
                std::uint64_t* words = nullptr;
                if (marks) {
                  words = detail::extend(*marks, (count + 63) / 64);
                  std::fill(words, words + (count + 63) / 64, std::uint64_t{0});
                }
                std::size_t n_h = 0;
                LaneOut sums_a{};
                // Each chunk in one go: its geometry and, when a pair is within H_ab, its kernel,
                // terms and sums. (Until 2026-12-25 every chunk's geometry and kernel came first
                // for the divider's latency to overlap; on this session's machine one loop that
                // skips the chunks with no pair within H is 2-5 % faster: docs/performance.md.)
                using Slot = detail::ChunkSlots<D>;
                Lanes g[Slot::count];
                auto terms_and_sums = [&](std::size_t j, std::uint32_t b0)
                                          __attribute__((always_inline)) {
                  s.b0 = b0;
                  for (int d = 0; d < D; ++d) s.dx[d] = g[d];
                  s.mb = g[Slot::mb];
                  s.r = g[Slot::r];
                  LaneOut terms_a{}, terms_b{};
                  if constexpr (cohesive) {
                    s.w = g[Slot::w];
                    s.F = g[Slot::F];
                    if constexpr (cohesive_dWdh) s.dWdh = g[Slot::dWdh];
                    detail::apply_lane_terms<PairRange::Cohesive>(s, terms_a, terms_b, copies...);
                  }
                  const LaneMask in_h{reinterpret_cast<LaneMask::Bits>(g[Slot::in_h].v)};
                  const unsigned bits = in_h.to_bits();
                  if (bits) {  // a quarter of the pairs in 2-D, an eighth in 3-D
                    // 1/h_ab = c/H_ab
                    detail::set_kernel<Kernel, smoothing_dWdh>(s, g[Slot::r2],
                                                               c * g[Slot::inv_H], in_h);
                    detail::apply_lane_terms<PairRange::Smoothing>(s, terms_a, terms_b, copies...);
                  }
                  detail::add_chunk<width>(reinterpret_cast<const Lanes*>(&terms_a),
                                           reinterpret_cast<const Lanes*>(&terms_b), b0,
                                           reinterpret_cast<Lanes*>(&sums_a), fields, stride);
                  if (recorded && bits) {  // each lane written, the next one over it if not in h
                    if constexpr (decltype(recording_dWdh)::value)
                      store_selected(recorded_dWdh + n_h, s.dWdh, bits);
                    n_h += detail::record_chunk(recorded + n_h, s.a, b0, s.F, bits);
                  }
                  if (words) {  // lane i is entry j + i
                    const std::size_t bit = j % 64;
                    words[j / 64] |= static_cast<std::uint64_t>(bits) << bit;
                    if (bit > 60 && (bits >> (64 - bit))) words[j / 64 + 1] |= bits >> (64 - bit);
                    n_h += static_cast<std::size_t>(__builtin_popcount(bits));
                  }
                };
                auto chunk = [&](std::size_t j, std::uint32_t b0, int lanes)
                                 __attribute__((flatten)) {
                  const unsigned in_H = detail::chunk_geometry<Kernel, cohesive, cohesive_dWdh, D>(
                      g, copied, xa, ha, c, b0, lanes);
                  mine += in_H;
                  if (in_H) terms_and_sums(j, b0);
                };
                detail::for_each_chunk(nb, count, chunk);
                if (shorts) shorts->resize(shorts->size() - (count + 3 - n_h));
                if (dwdh) dwdh->resize(dwdh->size() - (count + 3 - n_h));
                mine_recorded += n_h;
                detail::add_first<width>(reinterpret_cast<const Lanes*>(&sums_a), a, fields,
                                         stride);
              }
            },
            local_terms);
        if (shorts) shorts->trim();
        if (dwdh) dwdh->trim();
#pragma omp atomic
        in_range += mine;
#pragma omp atomic
        recorded_pairs += mine_recorded;
      },
      finish, list.write_windows());
  };
  if (record_h_derivatives)
    visit(std::true_type{});
  else
    visit(std::false_type{});
  PassCounts counts;
  counts.pairs_in_range = in_range;
  counts.pairs_recorded = recorded_pairs;
  return counts;
}

/// neighbor_pass for Pilot terms: the pairs within h0, from the near sub-list where it holds
/// them all, with the kernel at h0, four at a time; recording their chunks with F in `record`
/// if given (for lane_listed_chunk_pass).
template <class Kernel, class Out, int D, class Finish, class... Terms>
void lane_pilot_pass(PairAccumulator& acc, const NeighborList<D>& list,
                     const PairGeometry<D>& geo, ChunkLists* record, Finish&& finish,
                     const Terms&... terms) {
  static_assert(lane_pilot_available<Out, Terms...>, "Pilot terms with a lane form");
  constexpr bool gradient = detail::gradient_in_range<PairRange::Pilot, Terms...>;
  using LaneOut = typename detail::LanesOf<Out>::type;
  constexpr std::size_t width = sizeof(LaneOut) / sizeof(Lanes);
  static_assert(width * sizeof(double) <= sizeof(Out), "the lane form of every field");
  const std::size_t n = geo.x.size();
  LaneArrays<D> own;
  const LaneArrays<D>& arrays = detail::lane_arrays(geo, own);
  detail::prepare(record, omp_get_max_threads());
  auto visit = [&](auto recording) {  // decided once per pass, as in lane_neighbor_pass
  constexpr bool rec = decltype(recording)::value;
  acc.accumulate_fields<typename detail::Unpadded<Out>::type>(
      n,
      [&](int t, int nt, double* fields, std::size_t stride) {
        RecordVector<ListedChunk>* chunks = rec ? &(*record)[t].value : nullptr;
        const ThreadRange range = list.balanced_range(t, nt);
        const double* xs = reinterpret_cast<const double*>(geo.x.data());
        const double* ms = geo.m.data();
        const double h0_sq = geo.h0 * geo.h0, inv_h0 = 1.0 / geo.h0;
        const bool near = list.near_reach() >= geo.h0;
        const detail::LanePointers<D> copied(arrays);
        PairBlock& block = acc.block(t);
        const std::tuple<Terms...> local_terms{terms...};  // as in lane_neighbor_pass
        std::apply(
            [&](const auto&... copies) {
              LanePairSample<D> s;
              s.n = n;
              s.w = s.F = s.dWdh = 0.0;
              for (std::size_t a = range.lo; a < range.hi; ++a) {
                const std::size_t count = near ? list.near_count(a) : list.count(a);
                block.fit(count, D);
                const std::uint32_t* __restrict nb =
                    near ? list.near_neighbors(a, block.neighbors())
                         : list.neighbors(a, block.neighbors());
                s.a = static_cast<std::uint32_t>(a);
                s.ma = ms[a];
                const double* xa = xs + D * a;
                // at most one chunk a listed neighbour; each written, kept if it has a pair in h0
                ListedChunk* recorded = chunks ? detail::extend(*chunks, count) : nullptr;
                std::size_t n_in = 0;
                LaneOut sums_a{};
                auto chunk = [&](std::size_t, std::uint32_t b0, int lanes)
                                 __attribute__((flatten)) {
                  const Lanes r2 = detail::set_offsets(s, copied, xa, b0);
                  const LaneMask within = (r2 < h0_sq) & LaneMask::first(lanes);
                  s.r = sqrt(r2);
                  const auto k0 = Kernel::value_and_factor_inv(s.r, Lanes(inv_h0));
                  s.w = masked(k0.value, within);
                  if constexpr (gradient || rec) s.F = masked(k0.factor, within);
                  LaneOut terms_a{}, terms_b{};
                  detail::apply_lane_terms<PairRange::Pilot>(s, terms_a, terms_b, copies...);
                  detail::add_chunk<width>(reinterpret_cast<const Lanes*>(&terms_a),
                                           reinterpret_cast<const Lanes*>(&terms_b), b0,
                                           reinterpret_cast<Lanes*>(&sums_a), fields, stride);
                  if constexpr (rec) {
                    ListedChunk& c = recorded[n_in];
                    c.a = s.a;
                    c.b0 = b0;
                    s.F.store(c.factor);
                    n_in += within.to_bits() != 0;
                  }
                };
                detail::for_each_chunk(nb, count, chunk);
                if (chunks) chunks->resize(chunks->size() - (count - n_in));
                detail::add_first<width>(reinterpret_cast<const Lanes*>(&sums_a), a, fields,
                                         stride);
              }
            },
            local_terms);
        if (chunks) chunks->trim();
      },
      finish, list.write_windows());
  };
  if (record)
    visit(std::true_type{});
  else
    visit(std::false_type{});
}

namespace detail {
/// The body of lane_listed_chunk_pass (for PairAccumulator::accumulate_fields): each thread
/// takes the chunks it recorded, a's sums kept by b mod 4 and b's added by field as in the pilot
/// pass, x_b and m_b from the padded copies (those of the pass that recorded the chunks, or of
/// the same particles). The terms are copied into it.
template <class Out, int D, class... Terms>
auto listed_chunk_body(const ChunkLists& listed, const LaneArrays<D>& copies,
                       const Terms&... terms) {
  static_assert(lane_pilot_available<Out, Terms...>, "Pilot terms with a lane form");
  using LaneOut = typename detail::LanesOf<Out>::type;
  constexpr std::size_t width = sizeof(LaneOut) / sizeof(Lanes);
  static_assert(width * sizeof(double) <= sizeof(Out), "the lane form of every field");
  if (!copies.holds_copies(false))  // x and m: the chunks' F are recorded
    throw std::logic_error("lane chunk pass: the copies lack x or m");
  // flatten: with std::apply's call out of line the loop ran 21 % more instructions
  return [&listed, &copies, &terms...](int t, int, double* fields, std::size_t stride)
             __attribute__((flatten)) {
    const RecordVector<ListedChunk>& chunks = listed[t].value;
    if (chunks.empty()) return;
    const LanePointers<D> lanes(copies);
    const std::tuple<Terms...> local_terms{terms...};  // as in lane_neighbor_pass
    std::apply(
        [&](const auto&... term_copies) {
          LanePairSample<D> s;
          s.n = copies.n;
          s.r = s.w = s.dWdh = 0.0;
          LaneOut sums_a{};
          std::uint32_t current = chunks[0].a;
          double xa[D];
          for (const ListedChunk& c : chunks) {
            if (c.a != current) {
              detail::add_first<width>(reinterpret_cast<const Lanes*>(&sums_a), current, fields,
                                       stride);
              sums_a = LaneOut{};
              current = c.a;
            }
            s.a = c.a;
            s.ma = lanes.m[c.a];
            for (int d = 0; d < D; ++d) xa[d] = lanes.x[d][c.a];
            detail::set_offsets(s, lanes, xa, c.b0);
            s.F = Lanes::load(c.factor);
            LaneOut terms_a{}, terms_b{};
            detail::apply_lane_terms<PairRange::Pilot>(s, terms_a, terms_b, term_copies...);
            detail::add_chunk<width>(reinterpret_cast<const Lanes*>(&terms_a),
                                     reinterpret_cast<const Lanes*>(&terms_b), c.b0,
                                     reinterpret_cast<Lanes*>(&sums_a), fields, stride);
          }
          detail::add_first<width>(reinterpret_cast<const Lanes*>(&sums_a), current, fields,
                                   stride);
        },
        local_terms);
  };
}
}  // namespace detail

/// One pass of Pilot terms over the chunks lane_pilot_pass recorded, four pairs at a time with
/// the recorded F (no distances, no kernel), x_b and m_b from the padded copies of the particles
/// (LaneArrays): each thread takes the chunks it recorded. No write windows: the list may have
/// been rebuilt since, so each thread's sums span every particle.
template <class Out, int D, class Finish, class... Terms>
void lane_listed_chunk_pass(PairAccumulator& acc, const ChunkLists& listed,
                            const LaneArrays<D>& copies, Finish&& finish, const Terms&... terms) {
  acc.accumulate_fields<typename detail::Unpadded<Out>::type>(
      copies.n, detail::listed_chunk_body<Out, D>(listed, copies, terms...), finish);
}

}  // namespace sphdrop
