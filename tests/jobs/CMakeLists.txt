sphdrop_add_test(test_jobs SOURCES test_job_store.cpp test_worker_pool.cpp test_job_service.cpp
  LIBS sphdrop_jobs LABELS jobs)
