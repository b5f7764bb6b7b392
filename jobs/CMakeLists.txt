# jobs: the durable job queue (JobStore: SQLite for one machine, PostgreSQL for several),
# artifact directories, the worker pool that runs simulations, and JobService (submission
# rules) used by server/.
find_package(SQLite3 REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
# libzip (Debian libzip-dev) writes outputs.zip: a maintained library rather than our own ZIP code
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)

add_library(sphdrop_jobs
  job.cpp
  log.cpp
  job_store.cpp
  sqlite_job_store.cpp
  pg_connection.cpp
  pg_job_store.cpp
  artifacts.cpp
  disk_reserve.cpp
  job_log.cpp
  retention.cpp
  worker_pool.cpp
  lease_reaper.cpp
  periodic_task.cpp
  job_service.cpp
  real_runner.cpp
  sweep_submission.cpp
  sweep_assembler.cpp
  output_archive.cpp
)
target_link_libraries(sphdrop_jobs PUBLIC sphdrop_core sphdrop_sweep_plan PRIVATE SQLite::SQLite3 PkgConfig::LIBPQ PkgConfig::LIBZIP)
add_library(sphdrop::jobs ALIAS sphdrop_jobs)
sphdrop_precompile(sphdrop_jobs <nlohmann/json.hpp> <string> <vector> <mutex> <filesystem> <chrono>
  <functional> <thread>)
