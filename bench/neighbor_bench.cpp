// Neighbour-list build time on a 3-D drop-like cloud: a jittered cubic lattice (spacing 0.85,
// h = 2.3 with a 5 % spread, H = 2h) with and without a few stray particles of h = 10.6
// outside it, as an evaporated 3-D drop has (docs/performance.md, "Wide particles").
//
//   neighbor_bench [SIDE] [STRAYS] [BUILDS]     defaults 30 8 5
#include "core/neighbors/neighbor_list.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

using namespace sphdrop;

int main(int argc, char** argv) {
  const int side = argc > 1 ? std::atoi(argv[1]) : 30;
  const int strays = argc > 2 ? std::atoi(argv[2]) : 8;
  const int builds = argc > 3 ? std::atoi(argv[3]) : 5;
  using Vec = NeighborList<3>::Vec;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05), spread(0.95, 1.05);
  std::vector<Vec> x;
  std::vector<double> h;
  const double s = 0.85, half = 0.5 * (side - 1) * s;
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        x.push_back(Vec(i * s - half + jitter(rng), j * s - half + jitter(rng),
                        k * s - half + jitter(rng)));
        h.push_back(2.3 * spread(rng));
      }
  for (int q = 0; q < strays; ++q) {  // at the corners, a little outside
    const double r = 1.3 * half;
    x.push_back(Vec(q & 1 ? r : -r, q & 2 ? r : -r, q & 4 ? r : -r));
    h.push_back(10.6);
  }
  NeighborList<3> list;
  double best = 1e30;
  for (int b = 0; b < builds; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    list.build(x, h, 2.55, 2.0, 0.255, 2.55);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, sec);
  }
  std::printf("N = %zu (%d strays): best of %d builds %.4f s, %zu pairs listed\n", x.size(), strays,
              builds, best, list.pair_count());
  return 0;
}
