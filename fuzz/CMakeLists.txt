# libFuzzer harnesses (clang-14 with libfuzzer-14-dev): configure with
#   CXX=clang++-14 cmake -B build-fuzz -DSPHDROP_FUZZ=ON -DSPHDROP_SANITIZE=address,undefined
# and run e.g. build-fuzz/fuzz/fuzz_submit -max_total_time=60 fuzz/corpus/submit (see
# .ci/sanitizers.sh, which copies the seed corpus to a scratch directory first).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SPHDROP_FUZZ needs clang (libFuzzer): CXX=clang++-14")
endif()
add_executable(fuzz_submit fuzz_submit.cpp)
target_link_libraries(fuzz_submit PRIVATE sphdrop_server)
add_executable(fuzz_config fuzz_config.cpp)
target_link_libraries(fuzz_config PRIVATE sphdrop_core)
foreach(h fuzz_submit fuzz_config)
  target_link_options(${h} PRIVATE -fsanitize=fuzzer)
endforeach()
