# End-to-end tests of the service over real HTTP on 127.0.0.1 (random free ports).
sphdrop_add_test(test_server SOURCES test_http_api.cpp test_http_errors.cpp test_http_load.cpp
  test_pages.cpp test_route_table.cpp test_http_parts.cpp
  LIBS sphdrop_server sphdrop_render LABELS server)

# The restart tests run the real `sphdrop serve` as a child process (SIGKILL, SIGTERM).
sphdrop_add_test(test_server_restart SOURCES test_restart.cpp LIBS sphdrop_server LABELS server)
target_compile_definitions(test_server_restart PRIVATE SPHDROP_BIN="$<TARGET_FILE:sphdrop>")
add_dependencies(test_server_restart sphdrop)

# Jobs-side hardening (limits in every phase, cost limits, paths, manifest, disk full); some
# cases run `sphdrop serve` as a child process.
sphdrop_add_test(test_server_jobs SOURCES test_job_limits.cpp test_disk_full.cpp test_job_access.cpp LIBS sphdrop_server sphdrop_render
  LABELS server)
target_compile_definitions(test_server_jobs PRIVATE SPHDROP_BIN="$<TARGET_FILE:sphdrop>")
add_dependencies(test_server_jobs sphdrop)

# The hostile-client suite (issue 9): Python cases against the real `sphdrop serve`, one CTest
# per file. Debian's /usr/bin/python3 with python3-requests, -pytest, -owslib, -prometheus-client.
set(SPHDROP_PYTHON /usr/bin/python3 CACHE FILEPATH "Python 3 of the Debian packages the hostile suite uses")
foreach(case connections requests conformance metrics proxy)
  add_test(NAME hostile.test_${case}
    COMMAND ${SPHDROP_PYTHON} -m pytest -q -s -p no:cacheprovider test_${case}.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/hostile)
  set_tests_properties(hostile.test_${case} PROPERTIES LABELS "hostile;server" TIMEOUT 300
    ENVIRONMENT "SPHDROP_BIN=$<TARGET_FILE:sphdrop>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
