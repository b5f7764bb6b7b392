# Tests of the sweep module (tests mirror sweep/).
add_library(sphdrop_sweep_test_support STATIC sweep_test_support.cpp)
target_link_libraries(sphdrop_sweep_test_support PUBLIC sphdrop_sweep)
target_compile_definitions(sphdrop_sweep_test_support PRIVATE
  SPHDROP_SWEEP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")

foreach(name IN ITEMS sweep_spec summary local_sweep)
  sphdrop_add_test(sweep_${name}_test SOURCES ${name}_test.cpp
    LIBS sphdrop_sweep sphdrop_sweep_test_support LABELS sweep)
endforeach()

# `sphdrop sweep` end to end: bad arguments give one line and exit 2.
if(TARGET sphdrop)
  function(sphdrop_sweep_cli_test name args regex)  # ARGN: shell words run first
    add_test(NAME sweep_cli_${name}
      COMMAND sh -c "${ARGN} \"$<TARGET_FILE:sphdrop>\" ${args} 2>&1; echo rc=$?"
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(sweep_cli_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}" LABELS sweep)
  endfunction()
  set(t ${CMAKE_CURRENT_BINARY_DIR}/tmp/cli)
  sphdrop_sweep_cli_test(help "sweep --help" "usage: sphdrop sweep.*rc=0")
  sphdrop_sweep_cli_test(no_out "sweep - --vary kernel.adke.k=1,2" "^sphdrop sweep: missing --out DIR[^\n]*\nrc=2\n$")
  sphdrop_sweep_cli_test(bad_key "sweep - --vary kernel.k=1,2 --out ${t}" "^sphdrop sweep: /kernel/k: --vary: unknown key\nrc=2\n$")
  sphdrop_sweep_cli_test(bad_value "sweep - --vary kernel.adke.k=0.5,11 --out ${t}" "^sphdrop sweep: /vary/kernel.adke.k/1: must be in \\(0, 10\\]\nrc=2\n$")
  sphdrop_sweep_cli_test(nothing "sweep examples/quick-demo.json --out ${t}" "^sphdrop sweep: /: nothing to sweep[^\n]*\nrc=2\n$")
  sphdrop_sweep_cli_test(too_many "sweep - --vary kernel.adke.k=1,2,3 --vary fluid.b=0.1,0.2 --max-points 5 --out ${t}"
    "^sphdrop sweep: /: 6 points exceed the limit of 5\nrc=2\n$")
  sphdrop_sweep_cli_test(run "sweep - --out ${t}/run --set initial.lattice=[5,5] --set time.steps=20 --set output.frames=false --vary kernel.adke.k=0.8,1 --no-analyze"
    "sweep: p02 \\(kernel.adke.k=1\\): successful.*sphdrop sweep: 2 points, 2 successful, 0 failed in [0-9.]+ s -> [^\n]*/summary.csv, [^\n]*/sheet.png\nrc=0\n$"
    "rm -rf ${t}/run;")
  # with `sphdrop analyze` run by the same executable: its numbers land in summary.csv
  add_test(NAME sweep_cli_analyze COMMAND sh -c "rm -rf ${t}/analyze; \"$<TARGET_FILE:sphdrop>\" sweep - --out ${t}/analyze --set initial.lattice=[6,6] --set time.steps=40 --set output.frames=false --vary fluid.shear_viscosity=1 >/dev/null 2>&1; echo rc=$?; cut -d, -f16,19 ${t}/analyze/summary.csv"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(sweep_cli_analyze PROPERTIES LABELS sweep
    PASS_REGULAR_EXPRESSION "^rc=0\nke_max,radius_equivalent\n[0-9.e-]+,[0-9.e-]+\n$")
endif()
