// Test fixture tool: writes synthetic run folders (no simulation) for the command-line tests.
// usage: render_make_synthetic_run DIR [RUNS]  -> DIR/run0, DIR/run1, ... and DIR/ball (3-D)
#include "support.h"

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR [RUNS]\n", argv[0]);
    return 2;
  }
  const int runs = argc > 2 ? std::atoi(argv[2]) : 4;
  const double settings[4][3] = {{3, 0.9, 0.6}, {3, 1.0, 0.0}, {2, 0.9, 0.6}, {4, 0.8, 0.3}};
  for (int i = 0; i < runs; ++i) {
    const auto* s = settings[i % 4];
    const sphdrop::config::json patch = {
        {"kernel", {{"dilation", s[0]}, {"adke", {{"k", s[1]}, {"sensitivity", s[2]}}}}}};
    sphdrop::test::write_synthetic_run(std::filesystem::path(argv[1]) / ("run" + std::to_string(i)),
                                       patch, 5, 40.0 + 10 * i);
  }
  const sphdrop::config::json ball = {{"dimension", 3}, {"initial", {{"lattice", {8, 8, 8}}, {"spacing", 0.85}}}};
  sphdrop::test::write_synthetic_run(std::filesystem::path(argv[1]) / "ball", ball, 3, 20.0);
  return 0;
}
