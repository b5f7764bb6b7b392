# Node roles end to end: a real PostgreSQL (started by the test itself), one API-only node and
# three `sphdrop worker` processes on separate --data views of one shared directory; SIGKILL
# fail-over, cancel across nodes, a PostgreSQL restart under a running job (~30 s).
find_program(PYTHON3 python3)
if(PYTHON3 AND EXISTS ${SPHDROP_PG_BIN}/initdb)
  add_test(NAME multinode
    COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_multinode.py $<TARGET_FILE:sphdrop>
            --report ${CMAKE_BINARY_DIR}/multinode-report.json)
  set_tests_properties(multinode PROPERTIES LABELS "postgresql;multinode" TIMEOUT 600
    ENVIRONMENT "PG_BIN=${SPHDROP_PG_BIN}")
endif()
