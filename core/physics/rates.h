// The per-particle output of every momentum and energy term: its contributions to dv_a/dt
// and dU_a/dt. Terms of one pass add into the same Rates, as forces add into one net force.
#pragma once

namespace sphdrop {

/// R: double, or Lanes for four pairs at once (core/lane_pair_pass.h).
template <int D, class R = double>
struct Rates {
  R acc[D];  // dv_a/dt
  R dUdt;    // dU_a/dt
};

}  // namespace sphdrop
