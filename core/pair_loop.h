// The pair-loop driver. Every pair term of the model (core/physics/) is antisymmetric or
// symmetric in (a, b), so each pair is evaluated once and its contributions are added to both
// particles. A pass runs several terms over the same pairs (they share the distance and the
// kernel evaluations): each term is a small type with
//   using Out = ...;                        // its per-particle output, a struct of doubles
//   static constexpr PairRange range = ...; // the kernel range it is evaluated at
//   void operator()(const PairSample<D>&, Out& out_a, Out& out_b) const;
// and optionally `static constexpr bool uses_gradient` (false: a Pilot term needs W alone) and
// `uses_h_derivative` (true: it needs dW/dh of the pair, computed only then);
// and a pass's output is a struct deriving from every term's Out (PassOutputs<...>), so that
// terms writing the same quantity (the rates dv/dt and dU/dt) add into it.
//
// Threads work on contiguous ranges of first particles and add into their own scratch arrays;
// the sums are then reduced per particle in thread order. The result is deterministic for a
// given thread count; on one thread it does not depend on when the neighbour list was rebuilt
// (on several, the ranges are balanced by listed pairs, which a rebuild changes: see
// neighbor_list.h for how checkpoints keep a resume bit-identical all the same).
//
// A neighbour pass takes one first particle a at a time: the kernels of all its listed pairs in
// one branch-free loop that the compiler vectorises (columns in a per-thread PairBlock), the
// indices of the pairs within each range, then the terms over those pairs in index order, with
// a's own sums in registers.
#pragma once

#include "core/kernels/scaling.h"
#include "core/lanes.h"
#include "core/neighbors/neighbor_list.h"
#include "core/parallel.h"
#include "core/physics_params.h"
#include "core/record_vector.h"
#include "core/uninitialised_allocator.h"

#include <omp.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <type_traits>
#include <vector>

namespace sphdrop {

/// The per-particle outputs of the terms of one pass, side by side.
template <class... Outs>
struct PassOutputs : Outs... {};
/// The same, padded to a multiple of 4 doubles, so that in the pass's 64-byte aligned scratch no
/// particle's sums straddle two cache lines (for outputs of 7 or 8 doubles).
template <class... Outs>
struct alignas(32) PaddedPassOutputs : Outs... {};

/// Per-thread scratch of a neighbour pass: columns of per-pair reals (capacity() each), two
/// flag and two index columns for the pairs of one first particle, and its neighbour indices
/// when the list is coded. Grows once, to the longest neighbour list.
class PairBlock {
 public:
  void fit(std::size_t count, int dimension) {
    if (count <= cap_ && dimension == dimension_) return;
    cap_ = std::max(count, cap_);
    dimension_ = dimension;
    reals_.resize(cap_ * (dimension + 9));
    flags_.resize(cap_ * 2);
    indices_.resize(cap_ * 2);
    neighbors_.resize(cap_);
  }
  std::size_t capacity() const { return cap_; }
  double* column(int i) { return reals_.data() + i * cap_; }
  std::int64_t* flags(int i) { return flags_.data() + i * cap_; }
  std::uint32_t* indices(int i) { return indices_.data() + i * cap_; }
  std::uint32_t* neighbors() { return neighbors_.data(); }

 private:
  std::size_t cap_ = 0;
  int dimension_ = 0;
  std::vector<double> reals_;
  std::vector<std::int64_t> flags_;  // as wide as a double: the kernel loop's vector length stays 4
  std::vector<std::uint32_t> indices_;
  std::vector<std::uint32_t> neighbors_;  // the first particle's, decoded from a coded list
};

class PairAccumulator {
 public:
  /// Thread t's scratch for neighbour passes (valid for max_threads() threads).
  PairBlock& block(int t) { return blocks_[t].value; }

  /// In one parallel region: calls body(t, nt, out) on every thread, where out is that
  /// thread's array of n Out (particle a's at out[a]; the array starts on a 64-byte
  /// boundary), zeroed where the thread writes (all of it, unless `windows` are given for nt
  /// threads: then [lo[t], end[t]), and the body must write nowhere else); then, after a barrier,
  /// finish(a, sum) for every particle with its Out summed in thread order over the threads
  /// whose window holds it. The scratch outside the windows is never touched, so its memory
  /// pages are never made resident (a 3-D run of 10^6 particles on 2 threads: 95 B a particle).
  template <class Out, class Body, class Finish>
  void accumulate(std::size_t n, Body&& body, Finish&& finish, WriteWindows windows = {}) {
    check_output<Out>();
    const int max_threads = omp_get_max_threads();
    fit_threads(max_threads);
    if (max_threads == 1) {  // no parallel region: it costs 1.2 us even with one thread
      body(0, 1, zeroed_scratch<Out>(main_, 0, 1, n, windows));
      reduce<Out>(main_, ThreadRange(n, 0, 1), 1, finish);
      return;
    }
#pragma omp parallel num_threads(max_threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      body(t, nt, zeroed_scratch<Out>(main_, t, nt, n, windows));
#pragma omp barrier
      reduce<Out>(main_, ThreadRange(n, t, nt), nt, finish);
    }
  }

  /// As accumulate, with each thread's scratch by field: field w of particle a at
  /// fields[w * stride + a], stride >= n + 3 and a multiple of 8, so that the field of the four
  /// particles 4k .. 4k + 3 is one vector for any 4k < n. The window [lo, end) is zeroed with
  /// three entries more on either side (a vector that holds an entry of the window may reach
  /// them; they are not summed). body(t, nt, fields, stride); finish(a, sum) as there.
  template <class Out, class Body, class Finish>
  void accumulate_fields(std::size_t n, Body&& body, Finish&& finish, WriteWindows windows = {}) {
    check_field_output<Out>();
    const std::size_t stride = field_stride(n);
    const int max_threads = omp_get_max_threads();
    fit_threads(max_threads);
    if (max_threads == 1) {
      run_by_fields<Out>(main_, 0, 1, n, windows, body);
      reduce_fields<Out>(main_, ThreadRange(n, 0, 1), 1, stride, finish);
      return;
    }
#pragma omp parallel num_threads(max_threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      run_by_fields<Out>(main_, t, nt, n, windows, body);
#pragma omp barrier
      reduce_fields<Out>(main_, ThreadRange(n, t, nt), nt, stride, finish);
    }
  }

  /// accumulate (body, finish, windows) and accumulate_fields (field_body, field_finish, no
  /// windows) in one parallel region with one barrier: two passes over different pairs whose
  /// inputs are ready together. For each particle finish runs before field_finish, so where both
  /// add to the same quantity the sums are the same as those of the two passes one after the
  /// other. On two threads this saves a region's start and end and a barrier (about 5 us).
  template <class Out, class FieldOut, class Body, class Finish, class FieldBody,
            class FieldFinish>
  void accumulate_with_fields(std::size_t n, Body&& body, Finish&& finish, WriteWindows windows,
                              FieldBody&& field_body, FieldFinish&& field_finish) {
    check_output<Out>();
    check_field_output<FieldOut>();
    const std::size_t stride = field_stride(n);
    const int max_threads = omp_get_max_threads();
    fit_threads(max_threads);
    if (max_threads == 1) {
      body(0, 1, zeroed_scratch<Out>(main_, 0, 1, n, windows));
      run_by_fields<FieldOut>(companion_, 0, 1, n, {}, field_body);
      reduce<Out>(main_, ThreadRange(n, 0, 1), 1, finish);
      reduce_fields<FieldOut>(companion_, ThreadRange(n, 0, 1), 1, stride, field_finish);
      return;
    }
#pragma omp parallel num_threads(max_threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      body(t, nt, zeroed_scratch<Out>(main_, t, nt, n, windows));
      run_by_fields<FieldOut>(companion_, t, nt, n, {}, field_body);
#pragma omp barrier
      const ThreadRange range(n, t, nt);
      reduce<Out>(main_, range, nt, finish);
      reduce_fields<FieldOut>(companion_, range, nt, stride, field_finish);
    }
  }

 private:
  /// Each thread's scratch of a pass and the particles it holds (zeroed, summed).
  struct Scratch {
    std::vector<PerThread<UninitialisedVector<double>>> buffers;
    std::vector<double*> bases;          // each thread's aligned scratch of the current pass
    std::vector<std::size_t> lo, end;
    void fit(int max_threads) {
      if (static_cast<int>(buffers.size()) < max_threads) buffers.resize(max_threads);
      if (static_cast<int>(bases.size()) < max_threads) bases.resize(max_threads);
      if (static_cast<int>(lo.size()) < max_threads) lo.resize(max_threads);
      if (static_cast<int>(end.size()) < max_threads) end.resize(max_threads);
    }
  };

  template <class Out>
  static constexpr void check_output() {
    static_assert(std::is_trivially_copyable_v<Out> && sizeof(Out) % sizeof(double) == 0 &&
                      alignof(Out) % alignof(double) == 0,
                  "a pass output is a struct of doubles");
  }
  template <class Out>
  static constexpr void check_field_output() {
    static_assert(std::is_trivially_copyable_v<Out> && sizeof(Out) % sizeof(double) == 0,
                  "a pass output is a struct of doubles");
  }
  static std::size_t field_stride(std::size_t n) { return (n + 3 + 7) / 8 * 8; }

  void fit_threads(int max_threads) {
    main_.fit(max_threads);
    companion_.fit(max_threads);
    if (static_cast<int>(blocks_.size()) < max_threads) blocks_.resize(max_threads);
  }

  /// Thread t's scratch for n Out, zeroed in its window.
  template <class Out>
  static Out* zeroed_scratch(Scratch& sc, int t, int nt, std::size_t n, WriteWindows windows) {
    constexpr std::size_t width = sizeof(Out) / sizeof(double);
    const std::size_t len = n * width;
    UninitialisedVector<double>& mine = sc.buffers[t].value;
    if (mine.size() < len + 8) mine.resize(len + 8);  // grows once; pages untouched until used
    sc.bases[t] = aligned(mine);
    const bool windowed = windows.threads == nt;
    sc.lo[t] = windowed ? std::min(windows.lo[t], n) : 0;
    sc.end[t] = windowed ? std::min(windows.end[t], n) : n;
    std::memset(static_cast<void*>(sc.bases[t] + sc.lo[t] * width), 0,
                (sc.end[t] - std::min(sc.lo[t], sc.end[t])) * sizeof(Out));
    return std::launder(reinterpret_cast<Out*>(sc.bases[t]));
  }

  /// Thread t's scratch by field for n Out, zeroed in its window, then body(t, nt, fields,
  /// stride).
  template <class Out, class Body>
  static void run_by_fields(Scratch& sc, int t, int nt, std::size_t n, WriteWindows windows,
                            Body& body) {
    constexpr std::size_t width = sizeof(Out) / sizeof(double);
    const std::size_t stride = field_stride(n);
    UninitialisedVector<double>& mine = sc.buffers[t].value;
    if (mine.size() < width * stride + 8) mine.resize(width * stride + 8);
    double* base = sc.bases[t] = aligned(mine);
    const bool windowed = windows.threads == nt;
    const std::size_t lo = sc.lo[t] = windowed ? std::min(windows.lo[t], n) : 0;
    const std::size_t end = sc.end[t] = std::max(lo, windowed ? std::min(windows.end[t], n) : n);
    const std::size_t from = lo < 3 ? 0 : lo - 3, to = std::min(end + 3, stride);
    for (std::size_t w = 0; w < width; ++w)
      std::memset(static_cast<void*>(base + w * stride + from), 0, (to - from) * sizeof(double));
    body(t, nt, base, stride);
  }

  /// finish(a, sum) for a in `range`, with a's Out summed over the threads whose window holds
  /// it. Out of line: in the parallel region with the pair loop it changed GCC's code for the
  /// loop (grad_h 34 % slower).
  template <class Out, class Finish>
  [[gnu::noinline]] static void reduce(const Scratch& sc, ThreadRange range, int nt,
                                       Finish& finish) {
    constexpr std::size_t width = sizeof(Out) / sizeof(double);
    const double* const* base = sc.bases.data();
    const std::size_t* lo = sc.lo.data();
    const std::size_t* end = sc.end.data();
    Out sum;
    double* sums = reinterpret_cast<double*>(&sum);
    for (std::size_t a = range.lo; a < range.hi; ++a) {
      const std::size_t at = a * width;
      for (std::size_t w = 0; w < width; ++w) sums[w] = 0.0;
      for (int k = 0; k < nt; ++k) {
        if (a < lo[k] || a >= end[k]) continue;
        for (std::size_t w = 0; w < width; ++w) sums[w] += base[k][at + w];
      }
      finish(a, static_cast<const Out&>(sum));
    }
  }

  template <class Out, class Finish>
  [[gnu::noinline]] static void reduce_fields(const Scratch& sc, ThreadRange range, int nt,
                                              std::size_t stride, Finish& finish) {
    constexpr std::size_t width = sizeof(Out) / sizeof(double);
    Out sum;
    double* sums = reinterpret_cast<double*>(&sum);
    for (std::size_t a = range.lo; a < range.hi; ++a) {
      for (std::size_t w = 0; w < width; ++w) sums[w] = 0.0;
      for (int k = 0; k < nt; ++k) {
        if (a < sc.lo[k] || a >= sc.end[k]) continue;
        for (std::size_t w = 0; w < width; ++w) sums[w] += sc.bases[k][w * stride + a];
      }
      finish(a, static_cast<const Out&>(sum));
    }
  }

  /// The first 64-byte boundary in a scratch buffer (8 doubles are kept spare for it).
  static double* aligned(UninitialisedVector<double>& v) {
    const auto p = reinterpret_cast<std::uintptr_t>(v.data());
    return reinterpret_cast<double*>((p + 63) & ~static_cast<std::uintptr_t>(63));
  }
  Scratch main_;
  Scratch companion_;  // accumulate_with_fields's pass by field
  std::vector<PerThread<PairBlock>> blocks_;
};

/// A pass by field (a body and finish of PairAccumulator::accumulate_fields, no write windows) to
/// run in the parallel region of a pass by particle: listed_pair_pass and marked_pair_pass given
/// this in place of the PairAccumulator run both (PairAccumulator::accumulate_with_fields).
template <class FieldOut, class FieldBody, class FieldFinish>
struct WithFieldPass {
  PairAccumulator& acc;
  FieldBody& field_body;
  FieldFinish& field_finish;

  PairBlock& block(int t) { return acc.block(t); }
  template <class Out, class Body, class Finish>
  void accumulate(std::size_t n, Body&& body, Finish&& finish, WriteWindows windows = {}) {
    acc.accumulate_with_fields<Out, FieldOut>(n, body, finish, windows, field_body, field_finish);
  }
};

/// The kernel range a pair term is evaluated at: the pilot kernel h0, the cohesive kernel
/// H_ab (c h_ab or a fixed length), or the smoothing kernel h_ab = (h_a + h_b)/2.
enum class PairRange { Pilot, Cohesive, Smoothing };

/// One pair as the terms see it: b's effect on a (and a's on b). The masses come with the pair
/// (loaded once by the driver: terms that each read m[b] reloaded it after every write to
/// out[b], and held a pointer register each: docs/performance.md, "The masses with the
/// pair"). w, F = (1/r) dW/dr (so that grad_a W_ab = F dx) and dWdh = dW/dh are the
/// kernel's at the term's range; w is computed in neighbour passes only, F unless no term uses
/// it, dWdh only when a term asks for it. In passes over listed pairs r and w are not known and
/// left 0.
template <int D>
struct PairSample {
  using Vec = Eigen::Matrix<double, D, 1>;
  std::uint32_t a, b;
  double ma, mb;  // the masses of a and b
  Vec dx;         // x_a - x_b
  double r, w, F, dWdh;
};

/// (f_b - f_a) . (x_a - x_b) of a per-particle vector field f, such as the velocity.
template <int D>
inline double difference_dot(const Eigen::Matrix<double, D, 1>* f, const PairSample<D>& s) {
  return (f[s.b] - f[s.a]).dot(s.dx);
}
/// A per-particle scalar f of a and of b.
template <int D>
inline double of_a(const double* f, const PairSample<D>& s) { return f[s.a]; }
template <int D>
inline double of_b(const double* f, const PairSample<D>& s) { return f[s.b]; }

/// A pair recorded by a neighbour pass for the passes after it, with F at the recorded range.
struct ListedPair {
  std::uint32_t a, b;
  double factor;
};
using PairLists = std::vector<PerThread<RecordVector<ListedPair>>>;
using ScalarLists = std::vector<PerThread<RecordVector<double>>>;
/// Per thread, one bit for each listed pair of its first particles, set for the pairs within
/// h_ab; each particle's bits start on a 64-bit word (`kernel.pair_records: marked`).
using PairMarks = std::vector<PerThread<RecordVector<std::uint64_t>>>;

/// Where a neighbour pass records its pairs within h0 (pilot pass) or h_ab (otherwise): the
/// pairs with F, and, when `h_derivatives` is given, dW/dh of each in the same order.
struct PairRecord {
  PairLists* pairs = nullptr;
  ScalarLists* h_derivatives = nullptr;
};
/// Or, in a pass that is not a pilot pass, only marks for the pairs within h_ab. A type of its
/// own, so that a pass that stores pairs is compiled without the marks' code (with it, GCC
/// allocated the registers of grad_h's density pass worse: 38 % slower).
struct PairMarkRecord {
  PairMarks* marks = nullptr;
};

namespace detail {
template <class T, class = void>
struct uses_gradient : std::true_type {};
template <class T>
struct uses_gradient<T, std::void_t<decltype(T::uses_gradient)>>
    : std::bool_constant<T::uses_gradient> {};
template <class T, class = void>
struct uses_h_derivative : std::false_type {};
template <class T>
struct uses_h_derivative<T, std::void_t<decltype(T::uses_h_derivative)>>
    : std::bool_constant<T::uses_h_derivative> {};

template <PairRange R, class... Terms>
constexpr bool any_in_range = ((Terms::range == R) || ...);
template <PairRange R, class... Terms>
constexpr bool gradient_in_range = ((Terms::range == R && uses_gradient<Terms>::value) || ...);
template <PairRange R, class... Terms>
constexpr bool h_derivative_in_range =
    ((Terms::range == R && uses_h_derivative<Terms>::value) || ...);

template <PairRange R, class Out, int D, class... Terms>
inline void apply_terms(const PairSample<D>& s, Out& oa, Out& ob, const Terms&... terms) {
  (
      [&] {
        if constexpr (Terms::range == R)
          terms(s, static_cast<typename Terms::Out&>(oa), static_cast<typename Terms::Out&>(ob));
      }(),
      ...);
}

/// x_a - x_b into column entries dx[d * cap] (d < D) and |x_a - x_b|^2, for the vectorised
/// kernel loops.
template <int D>
inline double offset_and_distance2(const double* xa, const double* xb, double* dx,
                                   std::size_t cap) {
  double r2 = 0.0;
  for (int d = 0; d < D; ++d) {
    const double dd = xa[d] - xb[d];
    dx[d * cap] = dd;
    r2 = d == 0 ? dd * dd : r2 + dd * dd;
  }
  return r2;
}

/// dst += src, field by field (a pass output is a struct of doubles).
template <class Out>
inline void add_into(Out& dst, const Out& src) {
  constexpr std::size_t width = sizeof(Out) / sizeof(double);
  double* d = reinterpret_cast<double*>(&dst);
  const double* s = reinterpret_cast<const double*>(&src);
  for (std::size_t w = 0; w < width; ++w) d[w] += s[w];
}

/// Appends n elements for the caller to write to v and returns where they start.
template <class T>
inline T* extend(RecordVector<T>& v, std::size_t n) {
  const std::size_t old = v.size();
  v.resize(old + n);
  return v.data() + old;
}

/// How a neighbour pass that is not a pilot pass records its pairs within h_ab.
enum class Recording { pairs, pairs_and_dWdh, marks };
inline PairLists* recorded_pairs(const PairRecord& r) { return r.pairs; }
inline PairLists* recorded_pairs(const PairMarkRecord&) { return nullptr; }
inline ScalarLists* recorded_h_derivatives(const PairRecord& r) { return r.h_derivatives; }
inline ScalarLists* recorded_h_derivatives(const PairMarkRecord&) { return nullptr; }
inline PairMarks* recorded_marks(const PairRecord&) { return nullptr; }
inline PairMarks* recorded_marks(const PairMarkRecord& r) { return r.marks; }

/// Appends one particle's marks: bit k of its words set where within[k]. Out of line: inlined,
/// it made GCC outline the density pass's body from its parallel region (+54 % time).
[[gnu::noinline]] inline void append_marks(RecordVector<std::uint64_t>& marks,
                                           const std::int64_t* within, std::size_t count) {
  const std::size_t n_words = (count + 63) / 64;
  std::uint64_t* words = extend(marks, n_words);
  for (std::size_t w = 0; w < n_words; ++w) {
    const std::int64_t* flags = within + 64 * w;
    const std::size_t m = std::min<std::size_t>(64, count - 64 * w);
    std::uint64_t bits = 0;  // in a register: a vectorised reduction
    for (std::size_t j = 0; j < m; ++j) bits |= static_cast<std::uint64_t>(flags[j]) << j;
    words[w] = bits;
  }
}

/// Sizes a thread's records of the pairs within h_ab for its first particles `range` before a
/// neighbour pass fills them: marks from the list, and the first time pairs (and dW/dh) from
/// the pairs within h_ab being about 1/c^d of those listed, so that they do not grow by doubling
/// and then get trimmed (the two copies side by side were the peak of a 3-D run's memory).
template <int D>
void reserve_records(const NeighborList<D>& list, ThreadRange range, const CohesiveRange& cohesive,
                     RecordVector<ListedPair>* pairs, RecordVector<double>* dwdh,
                     RecordVector<std::uint64_t>* marks) {
  const std::size_t listed = list.pairs_in(range.lo, range.hi);
  if (marks) marks->reserve(listed / 64 + (range.hi - range.lo));
  const double c = cohesive.fixed() ? 1.0 : cohesive.c;
  if (pairs && pairs->capacity() == 0 && c > 1.0) {
    const double share = 1.25 / std::pow(c, D);
    const std::size_t estimate = static_cast<std::size_t>(share * static_cast<double>(listed)) + 64;
    pairs->reserve(estimate);
    if (dwdh) dwdh->reserve(estimate);
  }
}

template <class Lists>
void prepare(Lists* lists, int threads) {
  if (!lists) return;
  if (static_cast<int>(lists->size()) < threads) lists->resize(threads);
  for (auto& list : *lists) list.value.clear();
}
}  // namespace detail

template <int D>
struct LaneArrays;  // core/lane_pair_pass.h

/// Positions and smoothing lengths of a neighbour pass, with the pilot length h0 and the
/// cohesive range.
template <int D>
struct PairGeometry {
  const std::vector<Eigen::Matrix<double, D, 1>>& x;
  const std::vector<double>& h;
  double h0;
  CohesiveRange cohesive;
  const std::vector<double>& m;  // masses
  /// The same x, h and m copied for the lane passes, or null (then a lane pass copies them).
  const LaneArrays<D>* lanes = nullptr;
};

/// What a neighbour pass reports besides its sums.
struct PassCounts {
  std::size_t pairs_in_range = 0;  // pairs within the pass's outer range
  std::size_t pairs_recorded = 0;  // pairs written to the record or marked
};

/// One pass over the neighbour list (the engine runs the pilot pass, and the density pass where
/// every term has a lane form, in core/lane_pair_pass.h; this one is also the reference its
/// tests compare against). With Pilot terms it visits the pairs within h0 and gives
/// them the kernel at h0; otherwise the pairs within H_ab or h_ab, giving the Cohesive terms
/// the kernel at H_ab and, for the pairs within h_ab, the Smoothing terms the kernel at h_ab.
/// `record` receives the pairs within h0 (pilot) or h_ab (otherwise), per thread.
template <class Kernel, class Out, int D, class Record, class Finish, class... Terms>
PassCounts neighbor_pass(PairAccumulator& acc, const NeighborList<D>& list,
                         const PairGeometry<D>& geo, Record record, Finish&& finish,
                         const Terms&... terms) {
  using detail::gradient_in_range;
  using detail::h_derivative_in_range;
  constexpr bool pilot = detail::any_in_range<PairRange::Pilot, Terms...>;
  constexpr bool cohesive = detail::any_in_range<PairRange::Cohesive, Terms...>;
  constexpr bool smoothing = detail::any_in_range<PairRange::Smoothing, Terms...>;
  static_assert(!(pilot && (cohesive || smoothing)), "the pilot kernel has a pass of its own");
  const std::size_t n = geo.x.size();
  const auto& x = geo.x;
  const auto& h = geo.h;
  const int max_threads = omp_get_max_threads();
  constexpr bool marking = std::is_same_v<Record, PairMarkRecord>;
  static_assert(marking || std::is_same_v<Record, PairRecord>, "a PairRecord or PairMarkRecord");
  static_assert(!(pilot && marking), "marks are kept for the pairs within h_ab");
  PairLists* const record_pairs = detail::recorded_pairs(record);
  ScalarLists* const record_h_derivatives = detail::recorded_h_derivatives(record);
  PairMarks* const record_marks = detail::recorded_marks(record);
  detail::prepare(record_pairs, max_threads);
  detail::prepare(record_h_derivatives, max_threads);
  detail::prepare(record_marks, max_threads);
  std::size_t in_range = 0, recorded_pairs = 0;
  acc.accumulate<Out>(
      n,
      [&](int t, int nt, Out* out) {
        RecordVector<ListedPair>* shorts = record_pairs ? &(*record_pairs)[t].value : nullptr;
        RecordVector<double>* dwdh =
            record_h_derivatives ? &(*record_h_derivatives)[t].value : nullptr;
        RecordVector<std::uint64_t>* marks =
            record_marks ? &(*record_marks)[t].value : nullptr;
        std::size_t mine = 0, mine_recorded = 0;
        const ThreadRange range = list.balanced_range(t, nt);
        if constexpr (!pilot) detail::reserve_records(list, range, geo.cohesive, shorts, dwdh, marks);
        PairSample<D> s;
        s.F = s.dWdh = 0.0;
        static_assert(sizeof(typename PairSample<D>::Vec) == D * sizeof(double),
                      "positions are D contiguous doubles");
        const double* xs = reinterpret_cast<const double*>(x.data());
        const double* ms = geo.m.data();
        PairBlock& block = acc.block(t);
        if constexpr (pilot) {
          // as below: the kernel of every listed pair in a vectorised loop, then the terms
          const double h0_sq = geo.h0 * geo.h0, inv_h0 = 1.0 / geo.h0;
          // recording or not is decided once per pass, so that the pair loop has no branch
          auto visit_pilot = [&](auto recording) {
            constexpr bool rec = decltype(recording)::value;
            constexpr bool gradient = gradient_in_range<PairRange::Pilot, Terms...> || rec;
            constexpr bool h_derivative = h_derivative_in_range<PairRange::Pilot, Terms...>;
            const bool rec_dWdh = rec && dwdh;
            // the near sub-list holds every pair within h0 when it was built for h0 or more
            const bool near = list.near_reach() >= geo.h0;
            for (std::size_t a = range.lo; a < range.hi; ++a) {
              const std::size_t count = near ? list.near_count(a) : list.count(a);
              block.fit(count, D);
              const std::uint32_t* __restrict nb = near ? list.near_neighbors(a, block.neighbors())
                                                        : list.neighbors(a, block.neighbors());
              double* __restrict dx = block.column(0);
              double* __restrict rs = block.column(D);
              double* __restrict ws = block.column(D + 1);
              double* __restrict Fs = block.column(D + 2);
              double* __restrict dWs = block.column(D + 3);
              std::int64_t* __restrict within = block.flags(0);
              const std::size_t cap = block.capacity();
              double xa[D];
              for (int d = 0; d < D; ++d) xa[d] = xs[a * D + d];
#pragma omp simd
              for (std::size_t k = 0; k < count; ++k) {
                const std::size_t b = nb[k];
                const double r2 = detail::offset_and_distance2<D>(xa, xs + b * D, dx + k, cap);
                within[k] = r2 < h0_sq;
                const double r = std::sqrt(r2);
                rs[k] = r;
                const auto kv = Kernel::value_and_factor_inv(r, inv_h0);  // used within h0
                ws[k] = kv.value;
                if constexpr (gradient) Fs[k] = kv.factor;
                if constexpr (h_derivative || rec)
                  dWs[k] = h_derivative_from_scaling<D>(kv.value, kv.factor, r2, inv_h0);
              }
              std::uint32_t* __restrict ks = block.indices(0);
              std::size_t n_in = 0;
              for (std::size_t k = 0; k < count; ++k) {
                ks[n_in] = static_cast<std::uint32_t>(k);
                n_in += within[k];
              }
              mine += n_in;
              ListedPair* recorded = rec && shorts ? detail::extend(*shorts, n_in) : nullptr;
              double* recorded_dWdh = rec_dWdh ? detail::extend(*dwdh, n_in) : nullptr;
              s.a = static_cast<std::uint32_t>(a);
              s.ma = ms[a];
              Out out_a{};  // a's own pairs' sum, in registers (out[b] cannot alias it)
              for (std::size_t j = 0; j < n_in; ++j) {
                const std::size_t k = ks[j];
                s.b = nb[k];
                s.mb = ms[s.b];
                for (int d = 0; d < D; ++d) s.dx[d] = dx[d * cap + k];
                s.r = rs[k];
                s.w = ws[k];
                if constexpr (gradient) s.F = Fs[k];
                if (h_derivative || rec_dWdh) s.dWdh = dWs[k];
                detail::apply_terms<PairRange::Pilot>(s, out_a, out[s.b], terms...);
                if constexpr (rec) {
                  if (recorded) recorded[j] = {s.a, s.b, s.F};
                  if (recorded_dWdh) recorded_dWdh[j] = s.dWdh;
                }
              }
              detail::add_into(out[a], out_a);
            }
          };
          if (shorts || dwdh)
            visit_pilot(std::true_type{});
          else
            visit_pilot(std::false_type{});
        } else {
          // Cohesive terms see the pairs within H_ab, Smoothing terms those within h_ab (with
          // H_ab = c h_ab, c >= 1, the second set is inside the first; with a fixed H either
          // may be the longer). Each first particle's listed pairs go through three loops:
          // the kernels of all of them, without a branch, so that the compiler vectorises it
          // (gathering x_b and h_b); the Cohesive terms over those within H_ab; the Smoothing
          // terms over those within h_ab, each in index order.
          const CohesiveRange& range_H = geo.cohesive;
          constexpr bool cohesive_dWdh = h_derivative_in_range<PairRange::Cohesive, Terms...>;
          const double* hs = h.data();
          // how the pairs within h_ab are recorded is decided once per pass (see PairMarkRecord)
          auto visit = [&](auto fixed_H, auto recording) {
            constexpr bool fixed = decltype(fixed_H)::value;
            constexpr bool rec_dWdh = decltype(recording)::value == detail::Recording::pairs_and_dWdh;
            constexpr bool rec_marks = decltype(recording)::value == detail::Recording::marks;
            constexpr bool smoothing_dWdh =
                h_derivative_in_range<PairRange::Smoothing, Terms...> || rec_dWdh;
            const bool short_pairs = smoothing || shorts || rec_marks;
            const double c = cohesive ? range_H.c : 1.0;
            const double L = fixed ? range_H.length : 0.0;
            const double inv_L = fixed ? 1.0 / range_H.length : 0.0;
            for (std::size_t a = range.lo; a < range.hi; ++a) {
              const std::size_t count = list.count(a);
              block.fit(count, D);
              const std::uint32_t* __restrict nb = list.neighbors(a, block.neighbors());
              double* __restrict dx = block.column(0);  // D columns: dx[d * cap + k]
              double* __restrict rs = block.column(D);
              double* __restrict wH = block.column(D + 1);
              double* __restrict FH = block.column(D + 2);
              double* __restrict dWH = block.column(D + 3);
              double* __restrict wh = block.column(D + 4);  // these three by j < n_h
              double* __restrict Fh = block.column(D + 5);
              double* __restrict dWh = block.column(D + 6);
              double* __restrict inv_hs = block.column(D + 7);  // 1/h_ab by k
              double* __restrict r2s = block.column(D + 8);     // r^2 by k, for dW/dh
              std::int64_t* __restrict within_H = block.flags(0);
              std::int64_t* __restrict within_h = block.flags(1);
              const std::size_t cap = block.capacity();
              const double ha = hs[a];
              double xa[D];
              for (int d = 0; d < D; ++d) xa[d] = xs[a * D + d];
              std::size_t in = 0;
#pragma omp simd reduction(+ : in)
              for (std::size_t k = 0; k < count; ++k) {
                const std::size_t b = nb[k];
                const double r2 = detail::offset_and_distance2<D>(xa, xs + b * D, dx + k, cap);
                const double hab = 0.5 * (ha + hs[b]);
                const double Hab = fixed ? L : c * hab;
                const double outer = fixed ? std::max(Hab, hab) : Hab;
                const bool in_outer = r2 < outer * outer;
                in += in_outer;
                const double r = std::sqrt(r2);
                rs[k] = r;
                const double inv_H = fixed ? inv_L : 1.0 / Hab;
                if constexpr (cohesive) {
                  const bool inside = in_outer & (!fixed | (r < Hab));
                  within_H[k] = inside;
                  const auto kH = Kernel::value_and_factor_inv(r, inv_H);
                  wH[k] = kH.value;
                  FH[k] = kH.factor;
                  if constexpr (cohesive_dWdh)
                    dWH[k] = h_derivative_from_scaling<D>(kH.value, kH.factor, r2, inv_H);
                }
                within_h[k] = in_outer & (!(cohesive || fixed) | (r < hab));
                inv_hs[k] = fixed ? 1.0 / hab : c * inv_H;  // 1/h_ab = c/H_ab
                if constexpr (smoothing_dWdh) r2s[k] = r2;
              }
              mine += in;
              // the pairs within each range, in list order (no branch)
              std::uint32_t* __restrict ks_H = block.indices(0);
              std::uint32_t* __restrict ks_h = block.indices(1);
              std::size_t n_H = 0, n_h = 0;
              for (std::size_t k = 0; k < count; ++k) {
                ks_H[n_H] = static_cast<std::uint32_t>(k);
                n_H += cohesive && within_H[k];
                ks_h[n_h] = static_cast<std::uint32_t>(k);
                n_h += within_h[k];
              }
              // the kernel at h_ab only for the pairs within it (a quarter of those listed in
              // 2-D), vectorised again
              if (short_pairs) {
#pragma omp simd
                for (std::size_t j = 0; j < n_h; ++j) {
                  const std::size_t k = ks_h[j];
                  const double inv_h = inv_hs[k];
                  const auto kh = Kernel::value_and_factor_inv(rs[k], inv_h);
                  wh[j] = kh.value;
                  Fh[j] = kh.factor;
                  if constexpr (smoothing_dWdh)
                    dWh[j] = h_derivative_from_scaling<D>(kh.value, kh.factor, r2s[k], inv_h);
                }
              }
              if constexpr (rec_marks) {
                detail::append_marks(*marks, within_h, count);
                mine_recorded += n_h;
              }
              s.a = static_cast<std::uint32_t>(a);
              s.ma = ms[a];
              // a's own pairs' sum, in registers (out[b] cannot alias it)
              Out out_a{};
              auto sample = [&](std::size_t k) {
                s.b = nb[k];
                s.mb = ms[s.b];
                for (int d = 0; d < D; ++d) s.dx[d] = dx[d * cap + k];
                s.r = rs[k];
              };
              if constexpr (cohesive) {
                // a sum of its own for the Cohesive terms: the Smoothing fields stay out of the
                // registers of this loop (the two sets of terms write different fields, so the
                // result is the same as with one sum)
                Out out_H{};
                for (std::size_t j = 0; j < n_H; ++j) {
                  const std::size_t k = ks_H[j];
                  sample(k);
                  s.w = wH[k];
                  s.F = FH[k];
                  if constexpr (cohesive_dWdh) s.dWdh = dWH[k];
                  detail::apply_terms<PairRange::Cohesive>(s, out_H, out[s.b], terms...);
                }
                detail::add_into(out[a], out_H);
              }
              if (short_pairs) {
                ListedPair* recorded = shorts ? detail::extend(*shorts, n_h) : nullptr;
                double* recorded_dWdh = rec_dWdh ? detail::extend(*dwdh, n_h) : nullptr;
                for (std::size_t j = 0; j < n_h; ++j) {
                  sample(ks_h[j]);
                  s.w = wh[j];
                  s.F = Fh[j];
                  if constexpr (smoothing_dWdh) s.dWdh = dWh[j];
                  detail::apply_terms<PairRange::Smoothing>(s, out_a, out[s.b], terms...);
                  if (recorded) recorded[j] = {s.a, s.b, s.F};
                  if constexpr (rec_dWdh) recorded_dWdh[j] = s.dWdh;
                }
              }
              detail::add_into(out[a], out_a);
            }
          };
          using detail::Recording;
          auto visit_recording = [&](auto fixed_H) {
            if constexpr (marking)
              visit(fixed_H, std::integral_constant<Recording, Recording::marks>{});
            else if (dwdh)
              visit(fixed_H, std::integral_constant<Recording, Recording::pairs_and_dWdh>{});
            else
              visit(fixed_H, std::integral_constant<Recording, Recording::pairs>{});
          };
          if (range_H.fixed())
            visit_recording(std::true_type{});
          else
            visit_recording(std::false_type{});
        }
        if (shorts) shorts->trim();
        if (dwdh) dwdh->trim();
        if (shorts) mine_recorded = shorts->size();
#pragma omp atomic
        in_range += mine;
#pragma omp atomic
        recorded_pairs += mine_recorded;
      },
      finish, list.write_windows());
  PassCounts counts;
  counts.pairs_in_range = in_range;
  counts.pairs_recorded = recorded_pairs;
  return counts;
}

/// The pairs a neighbour pass recorded, for passes over them.
struct ListedPairs {
  const PairLists& pairs;
  const ScalarLists* h_derivatives = nullptr;  // when the pass recorded them
  WriteWindows windows{};  // of the list the pass walked, if it has not been rebuilt since
};

/// One pass over pairs recorded by neighbor_pass: every term (all of the recorded range R)
/// gets dx and F of the pair, and dW/dh when recorded. Each thread takes the pairs it recorded.
template <PairRange R, class Out, class Acc, int D, class Finish, class... Terms>
void listed_pair_pass(Acc& acc, ListedPairs listed,
                      const std::vector<Eigen::Matrix<double, D, 1>>& x,
                      const std::vector<double>& m, Finish&& finish,
                      const Terms&... terms) {
  static_assert(((Terms::range == R) && ...), "the terms' range is the recorded pairs' range");
  acc.template accumulate<Out>(
      x.size(),
      [&](int t, int, Out* out) {
        PairSample<D> s;
        s.r = s.w = s.dWdh = 0.0;
        const RecordVector<ListedPair>& pairs = listed.pairs[t].value;
        const double* dwdh =
            listed.h_derivatives ? (*listed.h_derivatives)[t].value.data() : nullptr;
        // the pairs come grouped by first particle: its sum stays in registers until the
        // first particle changes (out[b] cannot alias it)
        Out out_a{};
        std::uint32_t current = pairs.empty() ? 0 : pairs[0].a;
        for (std::size_t k = 0; k < pairs.size(); ++k) {
          const ListedPair& lp = pairs[k];
          if (lp.a != current) {
            detail::add_into(out[current], out_a);
            out_a = Out{};
            current = lp.a;
          }
          s.a = lp.a;
          s.b = lp.b;
          s.ma = m[lp.a];
          s.mb = m[lp.b];
          s.dx = x[lp.a] - x[lp.b];
          s.F = lp.factor;
          if (dwdh) s.dWdh = dwdh[k];
          detail::apply_terms<R>(s, out_a, out[lp.b], terms...);
        }
        if (!pairs.empty()) detail::add_into(out[current], out_a);
      },
      finish, listed.windows);
}


/// One pass over the pairs within h_ab that a neighbour pass marked (PairMarks): for each first
/// particle, its marked pairs' distance and kernel at h_ab computed again in one vectorised
/// loop, exactly as the neighbour pass computed them, then every term (all of range
/// Smoothing) over them in index order; dW/dh too when `h_derivatives`. The same pairs, the
/// same F and the same order as listed_pair_pass over stored pairs, so the same sums to the
/// bit, without 16 bytes a pair kept between the passes.
template <class Kernel, class Out, class Acc, int D, class Finish, class... Terms>
void marked_pair_pass(Acc& acc, const NeighborList<D>& list,
                      const PairGeometry<D>& geo, const PairMarks& marks, bool h_derivatives,
                      Finish&& finish, const Terms&... terms) {
  static_assert(((Terms::range == PairRange::Smoothing) && ...),
                "marks are kept for the pairs within h_ab");
  acc.template accumulate<Out>(
      geo.x.size(),
      [&](int t, int nt, Out* out) {
        const ThreadRange range = list.balanced_range(t, nt);
        const std::uint64_t* words = marks[t].value.data();
        const double* xs = reinterpret_cast<const double*>(geo.x.data());
        const double* hs = geo.h.data();
        const double* ms = geo.m.data();
        const bool fixed = geo.cohesive.fixed();
        const double c = geo.cohesive.c;
        PairBlock& block = acc.block(t);
        PairSample<D> s;
        s.r = s.w = s.dWdh = 0.0;
        for (std::size_t a = range.lo; a < range.hi; ++a) {
          const std::size_t count = list.count(a);
          block.fit(count, D);
          const std::uint32_t* __restrict nb = list.neighbors(a, block.neighbors());
          std::uint32_t* __restrict ks = block.indices(0);
          std::size_t n_h = 0;
          const std::size_t n_words = (count + 63) / 64;
          for (std::size_t w = 0; w < n_words; ++w)
            for (std::uint64_t bits = words[w]; bits; bits &= bits - 1)
              ks[n_h++] = static_cast<std::uint32_t>(64 * w + __builtin_ctzll(bits));
          words += n_words;
          double* __restrict dx = block.column(0);  // D columns: dx[d * cap + j]
          double* __restrict Fs = block.column(D);
          double* __restrict dWs = block.column(D + 1);
          const std::size_t cap = block.capacity();
          const double ha = hs[a];
          double xa[D];
          for (int d = 0; d < D; ++d) xa[d] = xs[a * D + d];
          // the arithmetic of neighbor_pass's kernel loop, so that F is the same to the bit
#pragma omp simd
          for (std::size_t j = 0; j < n_h; ++j) {
            const std::size_t b = nb[ks[j]];
            const double r2 = detail::offset_and_distance2<D>(xa, xs + b * D, dx + j, cap);
            const double hab = 0.5 * (ha + hs[b]);
            const double inv_h = fixed ? 1.0 / hab : c * (1.0 / (c * hab));
            const double r = std::sqrt(r2);
            const auto kh = Kernel::value_and_factor_inv(r, inv_h);
            Fs[j] = kh.factor;
            dWs[j] = h_derivatives ? h_derivative_from_scaling<D>(kh.value, kh.factor, r2, inv_h)
                                   : 0.0;
          }
          s.a = static_cast<std::uint32_t>(a);
          s.ma = ms[a];
          Out out_a{};  // a's own pairs' sum, in registers (out[b] cannot alias it)
          for (std::size_t j = 0; j < n_h; ++j) {
            s.b = nb[ks[j]];
            s.mb = ms[s.b];
            for (int d = 0; d < D; ++d) s.dx[d] = dx[d * cap + j];
            s.F = Fs[j];
            s.dWdh = dWs[j];
            detail::apply_terms<PairRange::Smoothing>(s, out_a, out[s.b], terms...);
          }
          detail::add_into(out[a], out_a);
        }
      },
      finish, list.write_windows());
}

}  // namespace sphdrop
