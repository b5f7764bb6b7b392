// Axis ticks at "nice" values (1, 2, 5 x 10^k on linear axes, decades on log axes) and their
// labels, shared by frame axes, colour bars and line plots.
#pragma once

#include <string>
#include <vector>

namespace sphdrop::render {

struct Tick {
  double value = 0.0;
  std::string label;
};

/// Ticks inside [lo, hi] (lo < hi) with a step of 1, 2 or 5 x 10^k giving about `target` ticks.
std::vector<Tick> linear_ticks(double lo, double hi, int target = 6);

/// Decade ticks 10^k inside [lo, hi] (0 < lo < hi), labelled "10⁻³"; when the range spans
/// more than `max_labels` decades only every n-th decade is kept.
std::vector<Tick> log_ticks(double lo, double hi, int max_labels = 8);

/// The step linear_ticks would use.
double nice_step(double lo, double hi, int target = 6);

/// `value` printed with just enough decimals for ticks `step` apart; a Unicode minus sign.
std::string format_tick(double value, double step);

/// The shortest of 1-6 decimals that represents `value` to 1e-9 (relative), e.g. "62.0",
/// "0.005": used for time labels.
std::string format_time(double value);

/// Replaces a leading '-' with U+2212 (typographic minus).
std::string typographic_minus(std::string text);

}  // namespace sphdrop::render
