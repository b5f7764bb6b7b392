cmake_minimum_required(VERSION 3.18)
project(sphdrop VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPHDROP_TESTS "Build the Catch2 test suite" ON)
option(SPHDROP_BENCH "Build the benchmarks in bench/" ON)
option(SPHDROP_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(SPHDROP_NATIVE "Tune for the build machine (-march=native) instead of SPHDROP_ARCH" OFF)
# x86-64-v3 (AVX2 + FMA: Intel Haswell 2013+, AMD Zen) is 10% faster than v2 on the engine's pair
# loops (measured, docs/performance.md); set -DSPHDROP_ARCH=x86-64-v2 for older CPUs.
set(SPHDROP_ARCH "x86-64-v3" CACHE STRING "x86-64 micro-architecture level for -march")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PkgConfig REQUIRED)

# Compile options shared by every sphdrop target (an INTERFACE target, not global flags).
add_library(sphdrop_options INTERFACE)
target_compile_options(sphdrop_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  $<$<BOOL:${SPHDROP_WERROR}>:-Werror>)
# -fno-math-errno: sqrt of a pair distance is then one instruction, which lets the kernel loops
# of core/pair_loop.h vectorise (errno is never read; results are the same IEEE values).
target_compile_options(sphdrop_options INTERFACE -fno-math-errno)
# -O3 for the Release engine; -march=SPHDROP_ARCH by default, native on request.
if(SPHDROP_NATIVE)
  target_compile_options(sphdrop_options INTERFACE $<$<CONFIG:Release>:-O3 -march=native>)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(sphdrop_options INTERFACE $<$<CONFIG:Release>:-O3 -march=${SPHDROP_ARCH}>)
else()
  target_compile_options(sphdrop_options INTERFACE $<$<CONFIG:Release>:-O3>)
endif()
# Sanitizer builds (the CI's sanitizer and fuzz stages, .ci/sanitizers.sh): every sphdrop target.
# Reports name source lines with the build type's debug information (RelWithDebInfo; the CI
# uses -O1 -gline-tables-only, which compiles faster).
set(SPHDROP_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread")
if(SPHDROP_SANITIZE)
  target_compile_options(sphdrop_options INTERFACE -fsanitize=${SPHDROP_SANITIZE}
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(sphdrop_options INTERFACE -fsanitize=${SPHDROP_SANITIZE})
endif()
option(SPHDROP_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only; coverage on every target)" OFF)
if(SPHDROP_FUZZ)
  target_compile_options(sphdrop_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
target_include_directories(sphdrop_options INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(sphdrop_options INTERFACE SPHDROP_VERSION="${PROJECT_VERSION}")

# Precompiled headers: the external headers that a target with many sources parses in every one
# of them (Eigen, nlohmann/json, cpp-httplib, Catch2: about 1-2 s each a source). Per target, so
# that each header is compiled with that target's own flags and definitions. The server library
# built in 44 s instead of 80 (docs/performance.md, "Build time: precompiled headers").
option(SPHDROP_PCH "Precompile the heavy headers of the targets with many sources" ON)
function(sphdrop_precompile target)
  if(SPHDROP_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(sweep)
add_subdirectory(jobs)
add_subdirectory(server)
add_subdirectory(app)

if(SPHDROP_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPHDROP_BENCH)
  add_subdirectory(bench)
endif()
if(SPHDROP_FUZZ)
  add_subdirectory(fuzz)
endif()
