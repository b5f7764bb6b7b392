// Polls a condition until it holds or a time runs out (tests of threads and processes).
#pragma once

#include <chrono>
#include <thread>

namespace sphdrop::testing {

/// Polls `pred` every `step_ms` for up to `seconds`; its last value.
template <class Pred>
bool eventually(Pred pred, double seconds, int step_ms = 5) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(step_ms));
  }
  return pred();
}

}  // namespace sphdrop::testing
