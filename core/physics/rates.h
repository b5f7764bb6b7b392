// The per-particle output of every momentum and energy term: its contributions to dv_a/dt
// and dU_a/dt. Terms of one pass add into the same Rates, as forces add into one net force.
#pragma once

namespace sphdrop {

template <int D>
struct Rates {
  double acc[D];  // dv_a/dt
  double dUdt;    // dU_a/dt
};

}  // namespace sphdrop
