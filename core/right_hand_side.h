// The right-hand side of the SPH equations: the pair physics of core/physics/ run by the
// pair-loop driver (pair_loop.h) with the kernel and the equation of state chosen once, when it
// is made (make_right_hand_side). Simulation owns one and integrates with it.
//
// One evaluation, in order: pilot density with h0; ADKE smoothing lengths; neighbour-list
// check (rebuild if needed); SPH and cohesive densities with the cohesive force and work; T and
// p; velocity and temperature gradients; stress and heat flux; their rates.
#pragma once

#include "core/neighbors/neighbor_list.h"
#include "core/pair_loop.h"
#include "core/particles.h"
#include "core/physics_params.h"

#include <memory>
#include <vector>

namespace sphdrop {

/// The closing half kick of a kick-drift-kick step, v += half_dt acc and U += half_dt dUdt of
/// the particles themselves, then T and p at the new U (as RightHandSide::thermo).
struct ClosingKick {
  double half_dt;
};

template <int D>
class RightHandSide {
 public:
  using Vec = typename Particles<D>::Vec;
  using Mat = typename Particles<D>::Mat;

  explicit RightHandSide(const PhysicsParams& params) : params_(params) {}
  virtual ~RightHandSide() = default;
  RightHandSide(const RightHandSide&) = delete;
  RightHandSide& operator=(const RightHandSide&) = delete;

  /// Pilot density, smoothing lengths, SPH and cohesive densities, and the cohesive force and
  /// work (acc and dUdt are set to them). With U also T and p of every particle, and
  /// bad_density() flags the particles at the EOS's density limit.
  virtual void densities(Particles<D>& p, const std::vector<Vec>& v,
                         const std::vector<double>* U) = 0;
  /// T and p from U at the current densities; flags bad densities.
  virtual void thermo(Particles<D>& p, const std::vector<double>& U) = 0;
  /// After densities() with U: velocity and temperature gradients, stress and heat flux, and
  /// their rates added to acc and dUdt. With a kick, each particle takes it as soon as its rates
  /// are final, in the rates pass's parallel finish, by the thread that finished them (the
  /// result is that of the same loop after the pass).
  virtual void stress_and_heat(Particles<D>& p, const std::vector<Vec>& v,
                               const ClosingKick* kick) = 0;
  /// Virial sum over a with in_region[a] of sum_b r_ab . F_ab (see Simulation::pair_virial).
  virtual double pair_virial(const Particles<D>& p,
                             const std::vector<unsigned char>& in_region) const = 0;

  /// Builds the neighbour list afresh from the current x and h, as the first evaluation of a
  /// new RightHandSide would. At a resume point (a checkpoint) this makes the continuing run's
  /// list, and so its thread shares and summation order, those of a run resumed from there.
  void rebuild_neighbor_list(const Particles<D>& p);

  const PhysicsParams& params() const { return params_; }
  const std::vector<unsigned char>& bad_density() const { return bad_density_; }
  double geometric_mean_pilot() const { return g_; }
  long neighbor_builds() const { return list_.builds(); }
  std::size_t neighbor_pairs() const { return list_.pair_count(); }
  std::size_t pairs_within_h() const { return pairs_h_; }
  std::size_t pairs_within_H() const { return pairs_H_; }

 protected:
  PhysicsParams params_;
  NeighborList<D> list_;
  PairAccumulator pairs_;
  PairLists short_pairs_;  // pairs within h_ab found by the density pass, per thread
  std::vector<unsigned char> bad_density_;
  double g_ = 1.0;
  std::size_t pairs_h_ = 0, pairs_H_ = 0;
};

/// The right-hand side with params.kernel and params.eos (throws std::invalid_argument for an
/// unknown kernel).
template <int D>
std::unique_ptr<RightHandSide<D>> make_right_hand_side(const PhysicsParams& params);

extern template class RightHandSide<2>;
extern template class RightHandSide<3>;
extern template std::unique_ptr<RightHandSide<2>> make_right_hand_side<2>(const PhysicsParams&);
extern template std::unique_ptr<RightHandSide<3>> make_right_hand_side<3>(const PhysicsParams&);

}  // namespace sphdrop
