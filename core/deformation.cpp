#include "core/deformation.h"

#include "core/diagnostics.h"
#include "core/scenarios.h"

#include <cmath>

namespace sphdrop {

namespace {

struct Trial {
  double max_aspect = 1;
  long steps_to_max = 0;
  bool failed = false;
};

template <int D>
Trial stretch_once(const PhysicsParams& params, const Particles<D>& start, double alpha,
                   Particles<D>* at_max, const DeformationStepHook& after_step) {
  constexpr long kMaxSteps = kImpulseMaxStepsPerTrial, kCheckEvery = 10, kFallingChecks = 20;
  Particles<D> p = start;
  for (std::size_t a = 0; a < p.size(); ++a) {
    p.v[a].setZero();
    p.v[a][0] = -alpha * p.x[a][0];
    p.v[a][1] = alpha * p.x[a][1];
  }
  Simulation<D> sim(params, std::move(p));
  Trial t;
  try {
    sim.refresh();
    int falling = 0;
    for (long s = 1; s <= kMaxSteps; ++s) {
      sim.step();
      if (after_step) after_step();
      if (s % kCheckEvery) continue;
      const double ab = measure(sim).aspect_ratio;
      if (ab > t.max_aspect) {
        t.max_aspect = ab;
        t.steps_to_max = s;
        falling = 0;
        if (at_max) *at_max = sim.particles();
      } else if (++falling >= kFallingChecks) {
        break;
      }
    }
  } catch (const NumericalFailure&) {
    t.failed = true;
  }
  return t;
}

}  // namespace

nlohmann::json ImpulseRelease::to_json() const {
  return {{"method", "impulse"},
          {"alpha", alpha},
          {"aspect_ratio_reached", aspect_ratio},
          {"time_to_max_elongation", time_to_max},
          {"trials", trials}};
}

template <int D>
ImpulseRelease release_by_impulse(Simulation<D>& sim, double target, double tolerance,
                                  const DeformationStepHook& after_step) {
  Particles<D> start = sim.particles();
  move_to_rest_frame(start);
  const PhysicsParams& params = sim.params();
  ImpulseRelease out;
  auto run = [&](double alpha, Particles<D>* at_max) {
    ++out.trials;
    return stretch_once<D>(params, start, alpha, at_max, after_step);
  };
  // bracket: a/b grows with alpha; a blow-up counts as too far
  double lo = 0.0, hi = 0.02;
  Trial t_hi = run(hi, nullptr);
  while (!t_hi.failed && t_hi.max_aspect < target && out.trials < kImpulseBracketTrials) {
    lo = hi;
    hi *= 2;
    t_hi = run(hi, nullptr);
  }
  double best = hi;
  double best_err = t_hi.failed ? 1e300 : std::fabs(t_hi.max_aspect - target);
  for (int i = 0; i < kImpulseBisections && best_err > tolerance * target; ++i) {
    const double mid = 0.5 * (lo + hi);
    const Trial t = run(mid, nullptr);
    if (!t.failed && std::fabs(t.max_aspect - target) < best_err) {
      best = mid;
      best_err = std::fabs(t.max_aspect - target);
    }
    if (t.failed || t.max_aspect > target)
      hi = mid;
    else
      lo = mid;
  }
  Particles<D> at_max;
  const Trial final_trial = run(best, &at_max);
  if (final_trial.failed || final_trial.steps_to_max == 0)
    throw NumericalFailure(0, -1, "impulse release: no stable stretch reached a/b = " +
                                      std::to_string(target));
  move_to_rest_frame(at_max);  // at rest at its maximum elongation; each particle keeps U and T
  sim = Simulation<D>(params, std::move(at_max));
  sim.refresh();
  out.alpha = best;
  out.aspect_ratio = final_trial.max_aspect;
  out.time_to_max = final_trial.steps_to_max * params.dt;
  return out;
}

template ImpulseRelease release_by_impulse<2>(Simulation<2>&, double, double,
                                              const DeformationStepHook&);
template ImpulseRelease release_by_impulse<3>(Simulation<3>&, double, double,
                                              const DeformationStepHook&);

}  // namespace sphdrop
