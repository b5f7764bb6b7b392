find_package(SQLite3 REQUIRED)
sphdrop_add_test(test_jobs SOURCES test_worker_pool.cpp test_job_service.cpp
  test_sqlite_job_store.cpp LIBS sphdrop_jobs SQLite::SQLite3 LABELS jobs)

# The JobStore contract, one list of cases run against every store (store_factories.h).
sphdrop_add_test(test_job_store_contract SOURCES job_store_contract.cpp
  LIBS sphdrop_jobs LABELS jobs)
