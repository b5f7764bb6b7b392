# The Python client (clients/python) against a real `sphdrop serve`, with Debian's python3 and
# its python3-requests / python3-pandas / python3-pytest (scripts/install-deps.sh). Label: python.
find_program(SPHDROP_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SPHDROP_SYSTEM_PYTHON OR NOT TARGET sphdrop)
  message(STATUS "python client tests: skipped (no /usr/bin/python3 or no sphdrop target)")
  return()
endif()
execute_process(COMMAND ${SPHDROP_SYSTEM_PYTHON} -c "import requests, pytest, pandas"
  RESULT_VARIABLE missing_modules OUTPUT_QUIET ERROR_QUIET)
if(missing_modules)
  message(STATUS "python client tests: skipped (python3-requests, -pytest or -pandas missing)")
  return()
endif()
set(client_dir ${PROJECT_SOURCE_DIR}/clients/python)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)  # pytest --basetemp needs its parent
add_test(NAME python_client
  COMMAND ${SPHDROP_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${client_dir}/tests
          --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp/pytest)
set_tests_properties(python_client PROPERTIES LABELS "python"
  ENVIRONMENT "SPHDROP_BIN=$<TARGET_FILE:sphdrop>" TIMEOUT 300)
# `pip install ./clients/python` works (offline: the installed setuptools, no build isolation);
# from a copy, so that setuptools' build/ and *.egg-info stay out of the source tree
set(venv ${CMAKE_CURRENT_BINARY_DIR}/tmp/venv)
add_test(NAME python_client_pip_install
  COMMAND sh -c "rm -rf ${venv} ${venv}-src && cp -r ${client_dir} ${venv}-src && rm -rf ${venv}-src/tests && ${SPHDROP_SYSTEM_PYTHON} -m venv --system-site-packages ${venv} && ${venv}/bin/pip install -q --no-index --no-build-isolation ${venv}-src && cd / && ${venv}/bin/python -c 'import sphdrop_client, sys; print(sphdrop_client.__version__, sphdrop_client.__file__)'")
set_tests_properties(python_client_pip_install PROPERTIES LABELS "python"
  PASS_REGULAR_EXPRESSION "^0.1.0 [^\n]*/tmp/venv/lib/python3[^\n]*/site-packages/sphdrop_client/__init__.py\n$")
