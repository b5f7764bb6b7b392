#include "render/ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sphdrop::render {

double nice_step(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi))
    throw std::invalid_argument("axis range needs finite lo < hi");
  const double raw = (hi - lo) / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  const double nice = fraction < 1.5 ? 1.0 : fraction < 3.0 ? 2.0 : fraction < 7.0 ? 5.0 : 10.0;
  return nice * magnitude;
}

std::string typographic_minus(std::string text) {
  if (!text.empty() && text[0] == '-') text.replace(0, 1, "\xE2\x88\x92");
  return text;
}

std::string format_tick(double value, double step) {
  char buffer[64];
  const double big = std::max(std::fabs(value), step);
  if (big >= 1e6 || step < 1e-5) {
    std::snprintf(buffer, sizeof buffer, "%.3g", value);
  } else {
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  }
  std::string text = buffer;
  if (text == "-0" || text.find_first_not_of("-0.") == std::string::npos) text.erase(0, text[0] == '-');
  return typographic_minus(text);
}

std::vector<Tick> linear_ticks(double lo, double hi, int target) {
  const double step = nice_step(lo, hi, target);
  std::vector<Tick> ticks;
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first; k * step <= hi + 1e-9 * step; k += 1.0) {
    const double v = k * step;
    ticks.push_back({v, format_tick(v, step)});
  }
  return ticks;
}

static std::string superscript(int exponent) {
  static const char* const digits[] = {"\u2070", "\u00B9", "\u00B2", "\u00B3", "\u2074",
                                       "\u2075", "\u2076", "\u2077", "\u2078", "\u2079"};
  std::string out = exponent < 0 ? "\u207B" : "";
  const std::string decimal = std::to_string(std::abs(exponent));
  for (char c : decimal) out += digits[c - '0'];
  return out;
}

std::vector<Tick> log_ticks(double lo, double hi, int max_labels) {
  if (!(lo > 0) || !(hi > lo)) throw std::invalid_argument("log axis range needs 0 < lo < hi");
  const int first = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
  const int last = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
  const int every = std::max(1, (last - first + max_labels) / std::max(max_labels, 1));
  std::vector<Tick> ticks;
  for (int e = first; e <= last; ++e)
    if ((e - first) % every == 0) ticks.push_back({std::pow(10.0, e), "10" + superscript(e)});
  return ticks;
}

std::string format_time(double value) {
  char buffer[64];
  for (int decimals = 1; decimals <= 6; ++decimals) {
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
    if (std::fabs(std::strtod(buffer, nullptr) - value) <= 1e-9 * std::max(1.0, std::fabs(value)))
      break;
  }
  return typographic_minus(buffer);
}

}  // namespace sphdrop::render
