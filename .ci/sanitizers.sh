#!/usr/bin/env bash
# CI stages of issue 9 (about 6 of the 25 minutes on 2 cores; each stage
# prints what it took):
#  1. one clang-14 build with AddressSanitizer + UndefinedBehaviorSanitizer (and libFuzzer's
#     coverage) of the jobs and server tests and both fuzz harnesses;
#  2. the jobs and server tests under it (the restart test, which needs the whole program, and
#     the Python suites run in the normal build);
#  3. both fuzzers side by side for FUZZ_SECONDS each (default 45) from a copy of the seed corpus;
#     a crash, leak or broken invariant fails the stage and leaves its input in build-asan/;
#  4. one ThreadSanitizer build of the worker-pool and store tests, and those tests.
# Needs: clang-14 libfuzzer-14-dev libclang-rt-14-dev libomp-14-dev (scripts/install-deps.sh).
# Warnings are errors in the main (gcc) build only: clang's -Wshadow differs.
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_SECONDS=${FUZZ_SECONDS:-45}  # 60 s gave 1.3e5 and 2.5e5 executions; the stage budget is tight
JOBS=$(nproc)
if [ -z "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ] && command -v ccache >/dev/null; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache
fi
export CC=clang-14 CXX=clang++-14
took() { echo "ci: $1 took $(( $(date +%s) - $2 )) s"; }
# Line tables only: reports still name file and line. Optimisation, measured 2026-12-24 on 2 cores:
# - ASan+UBSan at -O1, for the fuzzers: at -O0 fuzz_submit ran 326 inputs/s instead of 1948
#   (705 with only the pair loops, diagnostics and oscillation fit at -O0, which saved 25 s);
#   the test programs' own sources at -O0 (SPHDROP_TEST_COMPILE_OPTIONS): 142 of the build's
#   560 compiler-seconds at -O1;
# - TSan at -O0: build and tests 58 s instead of 147 s (its tests run 8 s instead of 9).

t=$(date +%s)
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
  -DSPHDROP_SANITIZE=address,undefined -DSPHDROP_TEST_COMPILE_OPTIONS=-O0 \
  -DSPHDROP_FUZZ=ON -DSPHDROP_BENCH=OFF -DSPHDROP_WERROR=OFF >/dev/null
cmake --build build-asan -j"$JOBS" --target test_jobs test_job_store_contract test_server \
  fuzz_submit fuzz_config
took "asan+ubsan build" "$t"

t=$(date +%s)
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
LSAN_OPTIONS=suppressions=$PWD/.ci/lsan.supp \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -R '^test_(jobs|job_store_contract|server):' -j"$JOBS" \
  --output-on-failure --timeout 600
took "asan+ubsan jobs and server tests" "$t"

t=$(date +%s)
pids=()
for h in submit config; do
  corpus=build-asan/fuzz-corpus-$h
  rm -rf "$corpus" && mkdir -p "$corpus" && cp fuzz/corpus/$h/* "$corpus"/
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    build-asan/fuzz/fuzz_$h -max_total_time="$FUZZ_SECONDS" -max_len=65536 -timeout=10 \
    -rss_limit_mb=2048 -dict=fuzz/json.dict -print_final_stats=1 \
    -artifact_prefix=build-asan/fuzz-$h- "$corpus" >build-asan/fuzz-$h.log 2>&1 &
  pids+=($!)
done
status=0
for i in 0 1; do wait "${pids[$i]}" || status=1; done
for h in submit config; do
  runs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' build-asan/fuzz-$h.log | grep -Eo '[0-9]+$' || echo 0)
  cov=$(grep -Eo 'cov: [0-9]+' build-asan/fuzz-$h.log | tail -1 || true)
  echo "ci: fuzz_$h: $runs executions in $FUZZ_SECONDS s, $cov, corpus $(ls build-asan/fuzz-corpus-$h | wc -l) inputs"
done
if [ "$status" != 0 ] || ls build-asan/fuzz-*-crash-* build-asan/fuzz-*-leak-* build-asan/fuzz-*-timeout-* >/dev/null 2>&1; then
  echo "ci: FAILED: a fuzzer found a problem:"; ls build-asan/fuzz-*-{crash,leak,timeout,oom}-* 2>/dev/null || true
  tail -50 build-asan/fuzz-submit.log build-asan/fuzz-config.log
  exit 1
fi
took "fuzzing (2 x $FUZZ_SECONDS s side by side)" "$t"

t=$(date +%s)
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O0 -gline-tables-only -DNDEBUG" -DSPHDROP_SANITIZE=thread \
  -DSPHDROP_BENCH=OFF -DSPHDROP_WERROR=OFF >/dev/null
cmake --build build-tsan -j"$JOBS" --target test_jobs test_job_store_contract
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
  ctest --test-dir build-tsan -R '^test_(jobs|job_store_contract):' -j"$JOBS" --output-on-failure \
  --timeout 600
took "tsan build and worker-pool/store tests" "$t"
