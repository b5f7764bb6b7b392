find_package(SQLite3 REQUIRED)
sphdrop_add_test(test_jobs SOURCES test_worker_pool.cpp test_job_service.cpp
  test_sqlite_job_store.cpp test_worker_leases.cpp test_artifacts.cpp LIBS sphdrop_jobs SQLite::SQLite3
  LABELS jobs)

# The JobStore contract: one list of cases (TEMPLATE_TEST_CASE) run against every store of
# store_factories.h. The SQLite cases run anywhere; the PostgreSQL cases need the real server
# that the `postgresql` fixture starts (initdb + pg_ctl, tests/jobs/pg_cluster.sh) and stops.
add_executable(test_job_store_contract job_store_contract.cpp $<TARGET_OBJECTS:sphdrop_catch_main>)
target_link_libraries(test_job_store_contract PRIVATE Catch2::Catch2 sphdrop_jobs)
target_compile_options(test_job_store_contract PRIVATE ${SPHDROP_TEST_COMPILE_OPTIONS})
catch_discover_tests(test_job_store_contract TEST_SPEC "*- SqliteStore"
  TEST_PREFIX "test_job_store_contract: " PROPERTIES LABELS jobs)

set(SPHDROP_PG_BIN /usr/lib/postgresql/15/bin CACHE PATH
    "PostgreSQL 15 server programs (initdb, pg_ctl) for the PostgreSQL tests")
if(EXISTS ${SPHDROP_PG_BIN}/initdb)
  # the socket path must stay short (108 bytes): a directory in /tmp per build tree
  string(MD5 build_tag "${CMAKE_BINARY_DIR}")
  string(SUBSTRING ${build_tag} 0 10 build_tag)
  set(SPHDROP_PG_DIR /tmp/sphdrop-pg-${build_tag} CACHE INTERNAL "")
  set(SPHDROP_PG_CONNINFO "host=${SPHDROP_PG_DIR} user=sphdrop dbname=postgres" CACHE INTERNAL "")
  set(cluster ${CMAKE_CURRENT_SOURCE_DIR}/pg_cluster.sh)
  add_test(NAME postgresql_start COMMAND bash ${cluster} start ${SPHDROP_PG_DIR})
  add_test(NAME postgresql_stop COMMAND bash ${cluster} stop ${SPHDROP_PG_DIR})
  set_tests_properties(postgresql_start PROPERTIES FIXTURES_SETUP postgresql
    LABELS "jobs;postgresql" ENVIRONMENT "PG_BIN=${SPHDROP_PG_BIN}")
  set_tests_properties(postgresql_stop PROPERTIES FIXTURES_CLEANUP postgresql
    LABELS "jobs;postgresql" ENVIRONMENT "PG_BIN=${SPHDROP_PG_BIN}")
  catch_discover_tests(test_job_store_contract TEST_SPEC "*- PgStore"
    TEST_PREFIX "test_job_store_contract: "
    # one value per property: catch_discover_tests splits lists (label: postgresql only)
    PROPERTIES LABELS postgresql FIXTURES_REQUIRED postgresql
      ENVIRONMENT "SPHDROP_TEST_PG=${SPHDROP_PG_CONNINFO}")
else()
  message(WARNING "PostgreSQL server programs not found in ${SPHDROP_PG_BIN} (apt-get install "
                  "postgresql-15): the PostgreSQL store tests are not registered")
endif()

# Sweeps: submission of a sweep and its children, and the assembler (tests/jobs/test_sweeps.cpp).
sphdrop_add_test(test_jobs_sweeps SOURCES test_sweeps.cpp LIBS sphdrop_jobs LABELS jobs)
