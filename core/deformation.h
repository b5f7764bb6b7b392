// Releasing an equilibrated drop from an elongated shape (paper sec. 3.2). Eq. 16 maps the
// positions affinely (scenarios.h); applied to a drop at a/b = 3 in one go it squeezes the
// surface particle chain at the ellipse tips past the van der Waals limit rho = 1/b. The
// impulse release reaches the same shape dynamically: the drop gets the pure-strain velocity
// field v = alpha (-x, y) (divergence-free, the flow of eq. 16), stretches against its surface
// tension while its particles rearrange, and is stopped (v = 0, each particle keeping its T) at
// its first maximum elongation; alpha is found by bracketing and bisection so that this maximum
// is the requested a/b.
#pragma once

#include "core/simulation.h"

#include <nlohmann/json.hpp>

#include <functional>

namespace sphdrop {

struct ImpulseRelease {
  double alpha = 0;          // strain rate of the initial velocity field
  double aspect_ratio = 1;   // a/b reached at the first maximum elongation
  double time_to_max = 0;    // how long the stretching took
  int trials = 0;            // simulations run by the search
  nlohmann::json to_json() const;
};

/// Bounds of the search: trials (bracketing, bisecting, one final) and steps per trial.
inline constexpr int kImpulseBracketTrials = 8, kImpulseBisections = 14;
inline constexpr int kImpulseMaxTrials = kImpulseBracketTrials + kImpulseBisections + 1;
inline constexpr long kImpulseMaxStepsPerTrial = 40000;
/// Upper bound of the time steps release_by_impulse runs (what a job's step limit counts).
inline constexpr long kImpulseMaxSteps = kImpulseMaxTrials * kImpulseMaxStepsPerTrial;

/// Called after every time step of the search; it may throw to abandon the release (a stop
/// request), and the exception propagates to the caller.
using DeformationStepHook = std::function<void()>;

/// Replaces `sim`'s particles by the drop at rest at a/b = target (within `tolerance`, relative),
/// centred on its centre of mass. Throws NumericalFailure if even small impulses blow up.
template <int D>
ImpulseRelease release_by_impulse(Simulation<D>& sim, double target, double tolerance = 0.005,
                                  const DeformationStepHook& after_step = {});

}  // namespace sphdrop
