# End-to-end tests of the service over real HTTP on 127.0.0.1 (random free ports).
sphdrop_add_test(test_server SOURCES test_http_api.cpp test_http_errors.cpp test_http_load.cpp
  test_route_table.cpp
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
