// Experiment (2026-12-24, docs/performance.md): what an OpenMP parallel region costs against
// the loop it runs, for the engine's short per-particle loops (900 particles in the paper's
// run). Times 100,000 regions of a one-operation loop over 900 items, then the same loop in
// this thread; with OMP_NUM_THREADS=1 the region still costs its fork and join.
// Not part of the build: g++ -std=c++17 -O3 -march=x86-64-v3 -fopenmp
//   bench/experiments/fork_join.cpp -o /tmp/fork_join &&
//   for t in 1 2; do GOMP_SPINCOUNT=30000 OMP_NUM_THREADS=$t /tmp/fork_join; done
#include <omp.h>

#include <cstdio>
#include <vector>

int main() {
  constexpr int n = 900, regions = 100000;
  std::vector<double> v(n, 1.0), a(n, 0.5);
  for (int repeat = 0; repeat < 3; ++repeat) {
    double start = omp_get_wtime();
    for (int r = 0; r < regions; ++r) {
#pragma omp parallel for schedule(static)
      for (int i = 0; i < n; ++i) v[i] += 0.5 * a[i];
    }
    const double in_region = (omp_get_wtime() - start) / regions * 1e6;
    start = omp_get_wtime();
    for (int r = 0; r < regions; ++r) {
      for (int i = 0; i < n; ++i) v[i] += 0.5 * a[i];
      asm volatile("" : : "r"(v.data()) : "memory");  // keep the loop from being folded
    }
    const double in_thread = (omp_get_wtime() - start) / regions * 1e6;
    std::printf("%d threads: %.2f us a region, %.2f us in this thread (%g)\n",
                omp_get_max_threads(), in_region, in_thread, v[3]);
  }
}
