// The pair-loop driver. Every pair term of the model (core/physics/) is antisymmetric or
// symmetric in (a, b), so each pair is evaluated once and its contributions are added to both
// particles. A pass runs several terms over the same pairs (they share the distance and the
// kernel evaluations): each term is a small type with
//   using Out = ...;                        // its per-particle output, a struct of doubles
//   static constexpr PairRange range = ...; // the kernel range it is evaluated at
//   void operator()(const PairSample<D>&, Out& out_a, Out& out_b) const;
// and a pass's output is a struct deriving from every term's Out (PassOutputs<...>), so that
// terms writing the same quantity (the rates dv/dt and dU/dt) add into it.
//
// Threads work on contiguous ranges of first particles and add into their own scratch arrays;
// the sums are then reduced per particle in thread order. The result is deterministic for a
// given thread count and does not depend on when the neighbour list was rebuilt.
#pragma once

#include "core/neighbors/neighbor_list.h"
#include "core/parallel.h"
#include "core/physics_params.h"

#include <omp.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <vector>

namespace sphdrop {

/// The per-particle outputs of the terms of one pass, side by side.
template <class... Outs>
struct PassOutputs : Outs... {};

class PairAccumulator {
 public:
  /// In one parallel region: calls body(t, nt, out) on every thread, where out is that
  /// thread's array of n zeroed Out (particle a's at out[a]); then, after a barrier,
  /// finish(a, sum) for every particle with its Out summed over threads in thread order.
  template <class Out, class Body, class Finish>
  void accumulate(std::size_t n, Body&& body, Finish&& finish) {
    static_assert(std::is_trivially_copyable_v<Out> && sizeof(Out) % sizeof(double) == 0 &&
                      alignof(Out) == alignof(double),
                  "a pass output is a struct of doubles");
    constexpr std::size_t width = sizeof(Out) / sizeof(double);
    const int max_threads = omp_get_max_threads();
    if (static_cast<int>(scratch_.size()) < max_threads) scratch_.resize(max_threads);
    const std::size_t len = n * width;
#pragma omp parallel num_threads(max_threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      std::vector<double>& mine = scratch_[t].value;
      if (mine.size() < len) mine.resize(len);  // grows once, on the first evaluation
      Out* out = ::new (static_cast<void*>(mine.data())) Out[n]();  // zeroed
      body(t, nt, out);
#pragma omp barrier
      const ThreadRange range(n, t, nt);
      Out sum;
      double* sums = reinterpret_cast<double*>(&sum);
      for (std::size_t a = range.lo; a < range.hi; ++a) {
        const std::size_t at = a * width;
        for (std::size_t w = 0; w < width; ++w) {
          double s = scratch_[0].value[at + w];
          for (int k = 1; k < nt; ++k) s += scratch_[k].value[at + w];
          sums[w] = s;
        }
        finish(a, static_cast<const Out&>(sum));
      }
    }
  }

 private:
  std::vector<PerThread<std::vector<double>>> scratch_;
};

/// The kernel range a pair term is evaluated at: the pilot kernel h0, the cohesive kernel
/// H_ab = c h_ab, or the smoothing kernel h_ab = (h_a + h_b)/2.
enum class PairRange { Pilot, Cohesive, Smoothing };

/// One pair as the terms see it: b's effect on a (and a's on b). w and F = (1/r) dW/dr are the
/// kernel's at the term's range, so that grad_a W_ab = F dx. In passes over listed pairs
/// (ListedPair) r and w are not known and left 0.
template <int D>
struct PairSample {
  using Vec = Eigen::Matrix<double, D, 1>;
  std::uint32_t a, b;
  Vec dx;  // x_a - x_b
  double r, w, F;
};

/// A pair within h_ab recorded by a neighbour pass for the passes after it, with F(r, h_ab).
struct ListedPair {
  std::uint32_t a, b;
  double factor;
};
using PairLists = std::vector<PerThread<std::vector<ListedPair>>>;

namespace detail {
template <PairRange R, class Out, int D, class... Terms>
inline void apply_terms(const PairSample<D>& s, Out& oa, Out& ob, const Terms&... terms) {
  (
      [&] {
        if constexpr (Terms::range == R)
          terms(s, static_cast<typename Terms::Out&>(oa), static_cast<typename Terms::Out&>(ob));
      }(),
      ...);
}
}  // namespace detail

/// Positions and smoothing lengths of a neighbour pass, with the pilot length h0 and the
/// cohesive range.
template <int D>
struct PairGeometry {
  const std::vector<Eigen::Matrix<double, D, 1>>& x;
  const std::vector<double>& h;
  double h0;
  CohesiveRange cohesive;
};

/// What a neighbour pass reports besides its sums.
struct PassCounts {
  std::size_t pairs_in_range = 0;   // pairs within the pass's outer range
  std::size_t pairs_recorded = 0;   // pairs within h_ab written to the lists
};

/// One pass over the neighbour list. With Pilot terms it visits the pairs within h0 and gives
/// them W(r, h0); otherwise the pairs within H_ab (or h_ab when no term is Cohesive), giving
/// the Cohesive terms W and F at H_ab and, for the pairs within h_ab, the Smoothing terms W and
/// F at h_ab. With `record` the pairs within h_ab are written to it (per thread) with F(r, h_ab).
template <class Kernel, class Out, int D, class Finish, class... Terms>
PassCounts neighbor_pass(PairAccumulator& acc, const NeighborList<D>& list,
                         const PairGeometry<D>& geo, PairLists* record, Finish&& finish,
                         const Terms&... terms) {
  constexpr bool pilot = ((Terms::range == PairRange::Pilot) || ...);
  constexpr bool cohesive = ((Terms::range == PairRange::Cohesive) || ...);
  constexpr bool smoothing = ((Terms::range == PairRange::Smoothing) || ...);
  static_assert(!(pilot && (cohesive || smoothing)), "the pilot kernel has a pass of its own");
  const std::size_t n = geo.x.size();
  const auto& x = geo.x;
  const auto& h = geo.h;
  const int max_threads = omp_get_max_threads();
  if (record) {
    if (static_cast<int>(record->size()) < max_threads) record->resize(max_threads);
    for (auto& pairs : *record) pairs.value.clear();
  }
  PassCounts counts;
  std::size_t in_range = 0;
  acc.accumulate<Out>(
      n,
      [&](int t, int nt, Out* out) {
        std::vector<ListedPair>* shorts = record ? &(*record)[t].value : nullptr;
        std::size_t mine = 0;
        const ThreadRange range = list.balanced_range(t, nt);
        PairSample<D> s;
        if constexpr (pilot) {
          const double h0_sq = geo.h0 * geo.h0, inv_h0 = 1.0 / geo.h0;
          for (std::size_t a = range.lo; a < range.hi; ++a)
            for (const std::uint32_t* it = list.begin(a); it != list.end(a); ++it) {
              const std::uint32_t b = *it;
              s.dx = x[a] - x[b];
              const double r2 = s.dx.squaredNorm();
              if (r2 >= h0_sq) continue;
              ++mine;
              s.a = static_cast<std::uint32_t>(a);
              s.b = b;
              s.r = std::sqrt(r2);
              s.w = Kernel::value_inv(s.r, inv_h0);
              detail::apply_terms<PairRange::Pilot>(s, out[a], out[b], terms...);
            }
        } else {
          // Cohesive terms see the pairs within H_ab, Smoothing terms those within h_ab. With
          // H_ab = c h_ab (c >= 1) the second set is inside the first: one test, and
          // 1/h_ab = c/H_ab; with a fixed H either may be the longer.
          const CohesiveRange& range_H = geo.cohesive;
          auto visit = [&](auto fixed_H) {
            constexpr bool fixed = decltype(fixed_H)::value;
            const double c = cohesive ? range_H.c : 1.0;
            const double inv_L = fixed ? 1.0 / range_H.length : 0.0;
            for (std::size_t a = range.lo; a < range.hi; ++a)
              for (const std::uint32_t* it = list.begin(a); it != list.end(a); ++it) {
                const std::uint32_t b = *it;
                const double hab = 0.5 * (h[a] + h[b]);
                const double Hab = fixed ? range_H.length : c * hab;
                const double outer = fixed ? std::max(Hab, hab) : Hab;
                s.dx = x[a] - x[b];
                const double r2 = s.dx.squaredNorm();
                if (r2 >= outer * outer) continue;
                ++mine;
                s.a = static_cast<std::uint32_t>(a);
                s.b = b;
                s.r = std::sqrt(r2);
                const double inv_H = fixed ? inv_L : 1.0 / Hab;
                if constexpr (cohesive) {
                  if (!fixed || s.r < Hab) {
                    const auto k = Kernel::value_and_factor_inv(s.r, inv_H);
                    s.w = k.value;
                    s.F = k.factor;
                    detail::apply_terms<PairRange::Cohesive>(s, out[a], out[b], terms...);
                  }
                }
                if ((cohesive || fixed) && s.r >= hab) continue;
                if (smoothing || shorts) {
                  const double inv_h = fixed ? 1.0 / hab : c * inv_H;  // 1/h_ab = c/H_ab
                  const auto k = Kernel::value_and_factor_inv(s.r, inv_h);
                  s.w = k.value;
                  s.F = k.factor;
                  detail::apply_terms<PairRange::Smoothing>(s, out[a], out[b], terms...);
                  if (shorts) shorts->push_back({s.a, b, s.F});
                }
              }
          };
          if (range_H.fixed())
            visit(std::true_type{});
          else
            visit(std::false_type{});
        }
        if (shorts) trim_capacity(*shorts);
#pragma omp atomic
        in_range += mine;
      },
      finish);
  counts.pairs_in_range = in_range;
  if (record)
    for (int t = 0; t < max_threads; ++t) counts.pairs_recorded += (*record)[t].value.size();
  return counts;
}

/// One pass over pairs recorded by neighbor_pass: every term (all of Smoothing range) gets
/// dx and F of the pair. Each thread takes the pairs it recorded.
template <class Out, int D, class Finish, class... Terms>
void listed_pair_pass(PairAccumulator& acc, const PairLists& lists,
                      const std::vector<Eigen::Matrix<double, D, 1>>& x, Finish&& finish,
                      const Terms&... terms) {
  static_assert(((Terms::range == PairRange::Smoothing) && ...),
                "listed pairs are the pairs within h_ab");
  acc.accumulate<Out>(
      x.size(),
      [&](int t, int, Out* out) {
        PairSample<D> s;
        s.r = s.w = 0.0;
        for (const ListedPair& lp : lists[t].value) {
          s.a = lp.a;
          s.b = lp.b;
          s.dx = x[lp.a] - x[lp.b];
          s.F = lp.factor;
          detail::apply_terms<PairRange::Smoothing>(s, out[lp.a], out[lp.b], terms...);
        }
      },
      finish);
}

}  // namespace sphdrop
