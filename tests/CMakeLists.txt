find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Extra compile options for the test programs' own sources (not the libraries they test): the
# ASan build of CI compiles them at -O0, its libraries and fuzzers at -O1 (.ci/sanitizers.sh).
set(SPHDROP_TEST_COMPILE_OPTIONS "" CACHE STRING
  "Extra compile options for the test programs' own sources, e.g. -O0")

add_library(sphdrop_catch_main OBJECT catch_main.cpp)
target_link_libraries(sphdrop_catch_main PUBLIC Catch2::Catch2)
target_compile_options(sphdrop_catch_main PRIVATE ${SPHDROP_TEST_COMPILE_OPTIONS})

# sphdrop_add_test(NAME SOURCES... LIBS lib...): one executable per test file, registered in CTest
# per test case so that failures are reported by name.
function(sphdrop_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:sphdrop_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
  target_compile_options(${name} PRIVATE ${SPHDROP_TEST_COMPILE_OPTIONS})
  list(LENGTH T_SOURCES source_count)
  if(source_count GREATER 1)  # one source gains nothing from a header compiled for it alone
    sphdrop_precompile(${name} <catch2/catch.hpp> <vector> <string> <cmath>)
  endif()
  # the checkout's path only where tests need it (keeps other objects path-independent)
  target_compile_definitions(${name} PRIVATE SPHDROP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # one OpenMP thread unless a test asks for more: CTest runs tests side by side, and spinning
  # OpenMP barriers on an oversubscribed machine are very slow
  catch_discover_tests(${name} TEST_PREFIX "${name}: "
    PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "OMP_NUM_THREADS=1"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()

add_subdirectory(core)
add_subdirectory(examples)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sweep/CMakeLists.txt)
  add_subdirectory(sweep)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/jobs/CMakeLists.txt)
  add_subdirectory(jobs)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
add_subdirectory(app)
add_subdirectory(clients)
add_subdirectory(browser)
