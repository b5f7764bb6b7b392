// How idle OpenMP threads wait at a barrier. libgomp's default lets a waiting thread spin for
// about 300,000 iterations (milliseconds) before it sleeps; on a machine where other processes
// (or the service's other jobs and HTTP threads) hold the cores, the spinning thread takes the
// core from the thread it waits for, and 2 threads ran 12x slower than 1 (bench/busy-machine.sh).
// A short spin (GOMP_SPINCOUNT = kSpinCount, ~tens of microseconds) keeps the quiet-machine
// barrier as fast as spinning while bounding the waste under load.
#pragma once

namespace sphdrop {

/// The spin count set when the user sets neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT.
inline constexpr const char* kSpinCount = "1000";

/// libgomp reads its wait policy once, when it is loaded, before main: so when neither variable
/// is set, this sets GOMP_SPINCOUNT and re-executes the program (/proc/self/exe) with the same
/// arguments. Returns normally when nothing needs doing or the re-execution fails (then the
/// run goes on with libgomp's default), and under valgrind. The process keeps its id. Call it
/// first thing in main, before any thread starts.
void choose_openmp_waiting(char** argv);

}  // namespace sphdrop
